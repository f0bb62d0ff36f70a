"""Joint accelerations from the task and the null-space vector (paper §4, Eq. 5-12).

Eq. 5:  q̈_cmd = J⁺ (ẍ_cmd - J̇q̇) + (I - J⁺J) ψ,   J⁺ = Jᵀ (J Jᵀ)⁻¹,

computed as ``ψ + J⁺ (ẍ_cmd - J̇q̇ - J ψ)``, which is the same vector without forming the 6×6
projector. The task is the swing-tip position (2 rows); during the arched reference the swing
foot's angle θ6 is added as a third row so the toe (or heel) pivot holds (the design note's
finding: left in the null space only, the support foot rocked and biased the estimate).

Eq. 12 as printed maximises the squared errors of Eq. 7-11; with positive gains the descent
direction is used:

    ψ = -k1 q̇ - k2 ∂φ_cogy/∂q - k3 ∂φ_cogx/∂q - k4 ∂φ_3rd/∂q - k5 ∂φ_6th/∂q

with φ_cogy = (s_y^d - s_y)² (Eq. 7), φ_cogx = (s_x^d - s_x)² (Eq. 8), φ_3rd = (θ3^d - θ3)²
(Eq. 9), φ_6th = (θ6^d - θ6)² (Eq. 11), so ∂φ/∂q = -2 (target - value) ∂value/∂q.

``J Jᵀ`` (2×2 or 3×3) is inverted in closed form with a tiny damping (``DAMPING``) so a
stretched leg cannot blow up the command.
"""

from __future__ import annotations

import math

from numba import njit

from .gains import Gain
from .layout import fields

__all__ = ["null_space_vector", "joint_accel", "Target", "TH3_D"]

DAMPING = 1e-8  # added to the diagonal of J Jᵀ [m²]
TH3_D = 0.5 * math.pi  # Eq. 9: the torso upright [rad]

# the performance functions' targets (Eq. 7-11), one workspace block
Target = fields("Target", (
    "sx_d",  # COG x [m] (Eq. 8)
    "sy_d",  # COG y [m] (Eq. 7)
    "h0",  # COG height above the support plane that sy_d keeps [m]
    "th6_d",  # swing-foot link angle θ6^d [rad] (Eq. 11)
    "sx_min",  # the COG x target stays ahead of this [m] (the support's heel, with a margin)
    "h_drop",  # the COG height target is lowered by this below h0 [m] ...
    "h_drop_d",  # ... which moves towards this, at the COG-x target's rate [m]
))


@njit(cache=True, inline="always")
def null_space_vector(kin, gains, targets, psi):
    """ψ of Eq. 12 (descent form), written into ``psi``.

    ``kin``: this tick's ``Kin``; ``gains``: the ``Gain`` block; ``targets``: the ``Target``
    block (θ3^d is ``TH3_D``).
    """
    qd, Jc, cog, th = kin.qd, kin.Jc, kin.cog, kin.th
    k1 = gains[Gain.k1]
    # -k2 ∂φ_cogy/∂q = 2 k2 (s_y^d - s_y) ∂s_y/∂q   (Eq. 7)
    ey = 2.0 * gains[Gain.k2] * (targets[Target.sy_d] - cog[1])
    ex = 2.0 * gains[Gain.k3] * (targets[Target.sx_d] - cog[0])  # Eq. 8
    e3 = 2.0 * gains[Gain.k4] * (TH3_D - th[3])  # Eq. 9-10: θ3 = α_s + π/2 + q1 + q2 + q3
    e6 = 2.0 * gains[Gain.k5] * (targets[Target.th6_d] - th[6])  # Eq. 11: every joint moves θ6
    for j in range(6):
        v = -k1 * qd[j] + ey * Jc[1, j] + ex * Jc[0, j] + e6  # Eq. 6: φ_dump = -q̇
        if j < 3:
            v += e3
        psi[j] = v


@njit(cache=True)
def joint_accel(J, dJdq, xdd, m, psi, qdd):
    """Eq. 5 for the first ``m`` task rows (2 or 3); result in ``qdd``."""
    # r = ẍ_cmd - J̇q̇ - J ψ
    r0 = xdd[0] - dJdq[0]
    r1 = xdd[1] - dJdq[1]
    r2 = xdd[2] - dJdq[2] if m == 3 else 0.0
    a00 = DAMPING
    a01 = 0.0
    a11 = DAMPING
    a02 = 0.0
    a12 = 0.0
    a22 = DAMPING
    for j in range(6):
        r0 -= J[0, j] * psi[j]
        r1 -= J[1, j] * psi[j]
        a00 += J[0, j] * J[0, j]
        a01 += J[0, j] * J[1, j]
        a11 += J[1, j] * J[1, j]
        if m == 3:
            r2 -= J[2, j] * psi[j]
            a02 += J[0, j] * J[2, j]
            a12 += J[1, j] * J[2, j]
            a22 += J[2, j] * J[2, j]
    # y = (J Jᵀ)⁻¹ r, closed form (symmetric 2×2 or 3×3)
    if m == 2:
        det = a00 * a11 - a01 * a01
        y0 = (a11 * r0 - a01 * r1) / det
        y1 = (a00 * r1 - a01 * r0) / det
        y2 = 0.0
    else:
        c00 = a11 * a22 - a12 * a12
        c01 = a02 * a12 - a01 * a22
        c02 = a01 * a12 - a02 * a11
        c11 = a00 * a22 - a02 * a02
        c12 = a01 * a02 - a00 * a12
        c22 = a00 * a11 - a01 * a01
        det = a00 * c00 + a01 * c01 + a02 * c02
        y0 = (c00 * r0 + c01 * r1 + c02 * r2) / det
        y1 = (c01 * r0 + c11 * r1 + c12 * r2) / det
        y2 = (c02 * r0 + c12 * r1 + c22 * r2) / det
    for j in range(6):
        v = psi[j] + J[0, j] * y0 + J[1, j] * y1
        if m == 3:
            v += J[2, j] * y2
        qdd[j] = v
