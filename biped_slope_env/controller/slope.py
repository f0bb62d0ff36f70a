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

__all__ = ["Arc", "slope_from_foot_angle"]


class Arc:
    """The arched reference about a touching toe (sign=+1) or heel (sign=-1)."""

    __slots__ = ("sign", "cx", "cy", "radius", "phi0", "th6_0", "t0", "omega", "t_stop")

    def __init__(self, sign: int, tip_x: float, tip_y: float, th6: float, t0: float,
                 toe_m: float, heel_m: float, omega: float) -> None:
        self.sign = sign
        self.phi0 = th6 + 0.5 * math.pi  # sole's forward direction at contact
        self.radius = toe_m if sign > 0 else heel_m
        c, s = math.cos(self.phi0), math.sin(self.phi0)
        # pivot: toe ahead of the sole point, heel behind it
        self.cx = tip_x + sign * self.radius * c
        self.cy = tip_y + sign * self.radius * s
        self.th6_0 = th6
        self.t0 = t0
        self.omega = omega
        self.t_stop = math.inf  # Case 2 begins (heel/toe strike, or the rotation is blocked)

    def stop(self, t: float) -> None:
        if t < self.t_stop:
            self.t_stop = t

    def reference(self, t: float):
        """(x, y, θ6, xd, yd, θ6d, xdd, ydd, θ6dd) of Eq. 13-18 at time t."""
        w = self.sign * self.omega
        te = min(t, self.t_stop) - self.t0
        if t >= self.t_stop:
            w_now = 0.0
        else:
            w_now = w
        phi = self.phi0 + w * te
        c, s = math.cos(phi), math.sin(phi)
        r = self.sign * self.radius
        # x = C - r (cos φ, sin φ)
        x = self.cx - r * c
        y = self.cy - r * s
        xd = r * s * w_now
        yd = -r * c * w_now
        xdd = r * c * w_now * w_now
        ydd = r * s * w_now * w_now
        return x, y, self.th6_0 + w * te, xd, yd, w_now, xdd, ydd, 0.0


def slope_from_foot_angle(th6: float) -> float:
    """Eq. 19: the ground's inclination [rad] from the swing foot link's absolute angle."""
    return th6 + 0.5 * math.pi
