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

Functions here are scalar and allocation-free; they return (pos, vel, acc) as 6 floats.
"""

from __future__ import annotations

import math

__all__ = ["nominal_tip", "smoothstep", "rotate"]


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


def smoothstep(t: float, duration: float):
    """Blend weight b(t) rising 0 -> 1 over ``duration``, with b' and b''."""
    if duration <= 0.0 or t >= duration:
        return 1.0, 0.0, 0.0
    u = t / duration
    return 3 * u * u - 2 * u**3, 6 * u * (1 - u) / duration, (6 - 12 * u) / duration**2


def rotate(angle: float, x: float, y: float):
    """Eq. 20: counter-clockwise rotation of (x, y) by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return c * x - s * y, s * x + c * y
