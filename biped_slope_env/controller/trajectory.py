"""Swing-tip reference (paper §3): Eq. 2-3 in the support foot's slope frame, rotated by Eq. 20.

Eq. 2-3 (corrected reading), in a frame at the support sole point aligned with the support
plane:

    x'(t) = D t / T - D/2   (t <= T),    held at D/2 after T
    y'(t) = H (1 - (2 x'/D)²)             peak H at x' = 0, zero at both ends

Eq. 20: the reference in the controller's (gravity-aligned) frame is ``R(+θ_slope) [x', y']``
with R the counter-clockwise rotation, so the step follows the estimated slope. (The printed
matrix is the clockwise rotation, which would make the foot dig into an upslope.)

Two additions the paper does not state (design note; both measured necessary):
- after T the foot keeps descending at ``descend_speed`` until a touch sensor fires; holding
  y' = 0 leaves it hovering over a downslope;
- each step starts from where the swing foot really is and blends into the nominal path with a
  smoothstep over ``blend_s``: on a slope the old support foot is not where Eq. 2-3 assumes.

Functions here are scalar, allocation-free and compiled (numba); ``swing_reference`` composes
them into the reference the PD of Eq. 4 tracks.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["nominal_tip", "smoothstep", "rotate", "swing_reference"]


@njit(cache=True)
def nominal_tip(t: float, D: float, H: float, T: float, descend: float):
    """Eq. 2-3 and the descent after T, in the slope frame: (x, y, xd, yd, xdd, ydd)."""
    if t <= T:
        vx = D / T
        x = vx * t - 0.5 * D  # Eq. 2
        y = H * (1.0 - (2.0 * x / D) ** 2)  # Eq. 3
        yd = -8.0 * H * x * vx / (D * D)
        ydd = -8.0 * H * vx * vx / (D * D)
        return x, y, vx, yd, 0.0, ydd
    return 0.5 * D, -descend * (t - T), 0.0, -descend, 0.0, 0.0


@njit(cache=True)
def smoothstep(t: float, duration: float):
    """Blend weight b(t) rising 0 -> 1 over ``duration``, with b' and b''."""
    if duration <= 0.0 or t >= duration:
        return 1.0, 0.0, 0.0
    u = t / duration
    return 3 * u * u - 2 * u**3, 6 * u * (1 - u) / duration, (6 - 12 * u) / duration**2


@njit(cache=True)
def rotate(angle: float, x: float, y: float):
    """Eq. 20: counter-clockwise rotation of (x, y) by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return c * x - s * y, s * x + c * y


@njit(cache=True)
def swing_reference(tau, D, H, T, descend, blend_s, alpha, start_x, start_y, start_th6,
                    ref_x, ref_xd, ref_xdd):
    """Eq. 2-3 rotated by the support plane (Eq. 20), blended from the measured start.

    Writes the tip reference (position, velocity, acceleration) into ``ref_*[0:2]`` and returns
    the swing-foot angle target θ6^d (Eq. 11): from the measured angle to the sole aligned
    with the support plane, over the same blend.
    """
    x, y, xd, yd, xdd, ydd = nominal_tip(tau, D, H, T, descend)
    x, y = rotate(alpha, x, y)
    xd, yd = rotate(alpha, xd, yd)
    xdd, ydd = rotate(alpha, xdd, ydd)
    b, bd, bdd = smoothstep(tau, blend_s)
    x0, y0 = rotate(alpha, -0.5 * D, 0.0)
    dx = start_x - x0
    dy = start_y - y0
    ref_x[0] = x + (1 - b) * dx
    ref_x[1] = y + (1 - b) * dy
    ref_xd[0] = xd - bd * dx
    ref_xd[1] = yd - bd * dy
    ref_xdd[0] = xdd - bdd * dx
    ref_xdd[1] = ydd - bdd * dy
    th_target = alpha - 0.5 * math.pi
    return th_target + (1 - b) * (start_th6 - th_target)
