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

from .layout import fields

__all__ = ["Arc", "arc_start", "arc_stop", "arc_reference", "slope_from_foot_angle"]

# an arc's state (one float64 block of len(Arc) in the gait state machine's workspace)
Arc = fields("Arc", (
    "sense",  # +1 about the toe (upslope), -1 about the heel (downslope)
    "cx", "cy",  # the pivot C [m]
    "radius",  # L7 or L8 [m]
    "phi0",  # the sole's forward direction at contact [rad]
    "th6_0",  # θ6 at contact [rad]
    "t0",  # contact time [s]
    "omega",  # ω_ref [rad/s]
    "t_stop",  # Case 2 from here on [s] (inf: still rotating)
))


@njit(cache=True)
def arc_start(arc, sense, tip_x, tip_y, th6, t0, toe_m, heel_m, omega):
    """Begin the arched reference about a touching toe (``sense`` = +1) or heel (-1)."""
    arc[Arc.sense] = sense
    arc[Arc.phi0] = th6 + 0.5 * math.pi  # sole's forward direction at contact
    arc[Arc.radius] = toe_m if sense > 0 else heel_m
    c, s = math.cos(arc[Arc.phi0]), math.sin(arc[Arc.phi0])
    # pivot: toe ahead of the sole point, heel behind it
    arc[Arc.cx] = tip_x + sense * arc[Arc.radius] * c
    arc[Arc.cy] = tip_y + sense * arc[Arc.radius] * s
    arc[Arc.th6_0] = th6
    arc[Arc.t0] = t0
    arc[Arc.omega] = omega
    arc[Arc.t_stop] = math.inf  # Case 2 begins (heel/toe strike, or the rotation is blocked)


@njit(cache=True)
def arc_stop(arc, t):
    """Case 2 from ``t`` on: hold the pose reached."""
    if t < arc[Arc.t_stop]:
        arc[Arc.t_stop] = t


@njit(cache=True)
def arc_reference(arc, t):
    """(x, y, θ6, xd, yd, θ6d, xdd, ydd, θ6dd) of Eq. 13-18 at time t."""
    sense = arc[Arc.sense]
    w = sense * arc[Arc.omega]
    t_stop = arc[Arc.t_stop]
    te = min(t, t_stop) - arc[Arc.t0]
    w_now = 0.0 if t >= t_stop else w
    phi = arc[Arc.phi0] + w * te
    c, s = math.cos(phi), math.sin(phi)
    r = sense * arc[Arc.radius]
    # x = C - r (cos φ, sin φ)
    x = arc[Arc.cx] - r * c
    y = arc[Arc.cy] - r * s
    xd = r * s * w_now
    yd = -r * c * w_now
    xdd = r * c * w_now * w_now
    ydd = r * s * w_now * w_now
    return x, y, arc[Arc.th6_0] + w * te, xd, yd, w_now, xdd, ydd, 0.0


@njit(cache=True)
def slope_from_foot_angle(th6):
    """Eq. 19: the ground's inclination [rad] from the swing foot link's absolute angle."""
    return th6 + 0.5 * math.pi
