"""Gravity's direction from the swing leg's own joint torques: an inclinometer without a sensor.

The paper's estimate (Eq. 19) is dead reckoning: each foot's angle is measured through the
chain from the previous support foot, whose inclination was itself estimated. Two things defeat
it, both measured on this model:

- on flat ground the feet's contact compliance leaves a few hundredths of a degree per step,
  which accumulate;
- on a downslope a foot that lands across the slope's ridge rolls over it in single support,
  and encoders plus touch sensors cannot see that roll (the next foot lands on the same plane
  and looks level): the estimate was wrong by about the whole slope.

While the swing foot hangs free, the swing hip, knee and ankle carry only the swing leg. For
point masses m_k at r_k from joint j (the controller's frame, which is rotated from the true
one by the unknown error Δ = α_true - α_est), Newton-Euler gives

    τ_j - J_arm q̈_j - Σ_k m_k r_k × a_k  =  g Σ_k m_k (r_k,x cos Δ - r_k,y sin Δ)

with τ the torque the controller itself applied and a_k the masses' accelerations from the
encoders (``J_k q̈ + J̇_k q̇``, q̈ from the encoder velocities' difference over one tick). Three
joints give three equations for (cos Δ, sin Δ); their least-squares solution gives Δ, and its
norm (which must be close to 1) tells whether the model explains the torques at all. This is
the reaction-torque-observer idea of the disturbance observer's own lineage, applied to the
swing leg.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["swing_gravity_error"]

GRAVITY = 9.81  # [m/s²]


@njit(cache=True, inline="always")
def swing_gravity_error(kin, mv, tau_chain, qdd, armature):
    """(Δ [rad], scale) from the swing leg's torques; scale ≈ 1 when the model fits.

    ``kin`` is this tick's ``Kin``; ``mv`` the ``Model`` (``kinematics.model_views``);
    ``tau_chain`` the torque
    applied last tick and ``qdd`` the acceleration it caused (the encoder velocities' change
    over one tick), both in chain order (``kinematics.to_chain``); ``armature`` the motors'
    [kg m²].
    """
    pts, th, thd = kin.pts, kin.th, kin.thd
    lengths, masses = mv.lengths, mv.masses
    # absolute angular accelerations of the links on the path to the swing sole (θ3 is off it)
    acc = np.empty(7)
    acc[0] = 0.0
    acc[1] = qdd[0]
    acc[2] = acc[1] + qdd[1]
    acc[3] = 0.0
    acc[4] = acc[2] + qdd[2] + qdd[3]
    acc[5] = acc[4] + qdd[4]
    acc[6] = acc[5] + qdd[5]
    # point accelerations along the path: a_child = a_parent + L (u'(θ) θ̈ - u(θ) θ̇²)
    # (pt_acc rows: 0 hip, 1 swing knee, 2 swing ankle, 3 swing sole)
    pt_acc = np.zeros((4, 2))
    ax = 0.0
    ay = 0.0
    row = 0
    for link in (1, 2, 4, 5, 6):
        c = math.cos(th[link])
        s = math.sin(th[link])
        w = thd[link]
        ax += lengths[link] * (-s * acc[link] - c * w * w)
        ay += lengths[link] * (c * acc[link] - s * w * w)
        if link >= 2:
            pt_acc[row, 0] = ax
            pt_acc[row, 1] = ay
            row += 1
    # normal equations for (cos Δ, sin Δ) over the three swing joints
    s11 = 0.0
    s12 = 0.0
    s22 = 0.0
    b1 = 0.0
    b2 = 0.0
    joint_pt = (3, 5, 6)
    for jj in range(3):
        jp = joint_pt[jj]
        A = 0.0
        B = 0.0
        inert = 0.0
        for k in range(jj + 5, 8):  # distal points: 5,6,7 / 6,7 / 7
            rx = pts[k, 0] - pts[jp, 0]
            ry = pts[k, 1] - pts[jp, 1]
            m = masses[k]
            kx = pt_acc[k - 4, 0]  # points 5, 6, 7 are rows 1, 2, 3
            ky = pt_acc[k - 4, 1]
            A += m * rx
            B += m * ry
            inert += m * (rx * ky - ry * kx)
        y = tau_chain[3 + jj] - armature * qdd[3 + jj] - inert
        # y = g (A c - B s): row (g A, -g B)
        r1 = GRAVITY * A
        r2 = -GRAVITY * B
        s11 += r1 * r1
        s12 += r1 * r2
        s22 += r2 * r2
        b1 += r1 * y
        b2 += r2 * y
    det = s11 * s22 - s12 * s12
    if det <= 1e-12:
        return 0.0, 0.0
    c = (s22 * b1 - s12 * b2) / det
    s = (s11 * b2 - s12 * b1) / det
    return math.atan2(s, c), math.sqrt(c * c + s * s)
