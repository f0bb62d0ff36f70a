"""Contact on an unknown slope (paper §5): the arched reference (Eq. 13-18) and Eq. 19.

Upslope, toe first (Eq. 13-18, corrected reading). At the toe's touch (t = t_toe) take the toe
point C = tip + L7 (cos φ0, sin φ0), with φ0 = θ6(t_toe) + π/2 the sole's forward direction.
Then rotate the sole about C at ω_ref until the heel touches (Case 1), and hold (Case 2):

    x_ref(t) = C - L7 (cos φ, sin φ),     φ = φ0 + ω_ref (t - t_toe)        (Eq. 13-16)
    θ6^d(t)  = θ6(t_toe) + ω_ref (t - t_toe)                                (Eq. 17-18)

(The printed Eq. 13-16 jump by L7 in y at t_toe and Eq. 17-18 restart from -π/2; rotating about
the measured toe from the measured angle is their evident intent.)

Downslope, heel first (the paper: "the similar approach is applicable to the heel motion"):
the same about the heel point, radius L8, at -ω_ref.

Eq. 19: θ_slope = θ6(t_heel) + π/2 (the printed form drops the π/2): once toe and heel both
touch, the sole lies on the ground and its angle is the ground's.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["ARC_SIZE", "arc_start", "arc_stop", "arc_reference", "slope_from_foot_angle"]

# layout of an arc's state (one float64 array of ARC_SIZE, in the gait state machine's workspace)
SIGN, CX, CY, RADIUS, PHI0, TH6_0, T0, OMEGA, T_STOP, ARC_SIZE = range(10)


@njit(cache=True)
def arc_start(arc, sign, tip_x, tip_y, th6, t0, toe_m, heel_m, omega):
    """Begin the arched reference about a touching toe (``sign`` = +1) or heel (-1)."""
    arc[SIGN] = sign
    arc[PHI0] = th6 + 0.5 * math.pi  # sole's forward direction at contact
    arc[RADIUS] = toe_m if sign > 0 else heel_m
    c, s = math.cos(arc[PHI0]), math.sin(arc[PHI0])
    # pivot: toe ahead of the sole point, heel behind it
    arc[CX] = tip_x + sign * arc[RADIUS] * c
    arc[CY] = tip_y + sign * arc[RADIUS] * s
    arc[TH6_0] = th6
    arc[T0] = t0
    arc[OMEGA] = omega
    arc[T_STOP] = math.inf  # Case 2 begins (heel/toe strike, or the rotation is blocked)


@njit(cache=True)
def arc_stop(arc, t):
    """Case 2 from ``t`` on: hold the pose reached."""
    if t < arc[T_STOP]:
        arc[T_STOP] = t


@njit(cache=True)
def arc_reference(arc, t):
    """(x, y, θ6, xd, yd, θ6d, xdd, ydd, θ6dd) of Eq. 13-18 at time t."""
    sign = arc[SIGN]
    w = sign * arc[OMEGA]
    t_stop = arc[T_STOP]
    te = min(t, t_stop) - arc[T0]
    w_now = 0.0 if t >= t_stop else w
    phi = arc[PHI0] + w * te
    c, s = math.cos(phi), math.sin(phi)
    r = sign * arc[RADIUS]
    # x = C - r (cos φ, sin φ)
    x = arc[CX] - r * c
    y = arc[CY] - r * s
    xd = r * s * w_now
    yd = -r * c * w_now
    xdd = r * c * w_now * w_now
    ydd = r * s * w_now * w_now
    return x, y, arc[TH6_0] + w * te, xd, yd, w_now, xdd, ydd, 0.0


@njit(cache=True)
def slope_from_foot_angle(th6):
    """Eq. 19: the ground's inclination [rad] from the swing foot link's absolute angle."""
    return th6 + 0.5 * math.pi
