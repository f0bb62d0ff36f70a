"""One control tick's arithmetic, compiled: Eq. 4, the COG targets, Eq. 5-12, and the DOB.

Given this tick's kinematics (``kinematics.chain_kinematics``) and the references the gait
state machine chose, ``joint_command`` computes

1. the task acceleration command, Eq. 4: ẍ_cmd = ẍ_ref + Kp (x_ref - x) + Kv (ẋ_ref - ẋ), over
   ``m`` task rows (2: tip x, y; 3: with θ6 during the arched reference);
2. the COG targets: x at the midpoint of the two soles' centres, moving at most ``dmax`` per
   tick (Eq. 8), and y a constant height ``h0`` above the estimated support plane (Eq. 7);
3. ψ of Eq. 12 (``nullspace.null_space_vector``) and q̈_cmd of Eq. 5 (``nullspace.joint_accel``);
   in double support (``m == 0``) every joint is only damped, q̈_cmd = -k1 q̇;
4. the map from chain joints to physical joints, the DOB's nominal inertias, and the DOB
   (``dob.dob_step``), which writes the torques.

It is one call so that the per-tick cost stays close to the physics' own (issue 5); the
equations stay in their own functions, which this one only sequences.
"""

from __future__ import annotations

import math

from numba import njit

from .dob import dob_step
from .kinematics import kin_views
from .nullspace import joint_accel, null_space_vector

__all__ = ["joint_command"]


@njit(cache=True)
def joint_command(m, support, alpha, kin, ref, gains, targets, consts, perm, sign, qd_phys,
                  dob_state, dob_scal, scratch):
    """Torques for this tick, written into ``dob_state[TAU]``.

    ``kin``: a ``ChainState.buf``; ``ref``: rows x, ẋ, ẍ of the task reference (3 × 3);
    ``gains`` = (Kp, Kv, k1, k2, k3, k4, k5); ``targets`` = (sx_d, sy_d, h0, θ6^d), of which
    sx_d and sy_d are updated; ``consts`` = (sole centre [m], COG-x step per tick [m],
    armature, foot inertia [kg m²], DOB inertia scale); ``scratch`` rows: ẍ_cmd, ψ, q̈_cmd
    (chain), q̈_cmd (physical), J_n.
    """
    q, qd, pts, th, thd, Jt, dJdq, cog, Jc, Mdiag, tipv = kin_views(kin)
    ref_x, ref_xd, ref_xdd = ref[0], ref[1], ref[2]
    xdd_cmd, psi, qdd, qdd_phys, Jn = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    sole_center, dmax = consts[0], consts[1]
    Kp, Kv, k1 = gains[0], gains[1], gains[2]
    if m == 0:  # double support: damp every joint, no servo on the closed chain
        for j in range(6):
            qdd[j] = -k1 * qd[j]
    else:
        # Eq. 4 on the task rows
        xdd_cmd[0] = ref_xdd[0] + Kp * (ref_x[0] - pts[7, 0]) + Kv * (ref_xd[0] - tipv[0])
        xdd_cmd[1] = ref_xdd[1] + Kp * (ref_x[1] - pts[7, 1]) + Kv * (ref_xd[1] - tipv[1])
        if m == 3:
            xdd_cmd[2] = ref_xdd[2] + Kp * (ref_x[2] - th[6]) + Kv * (ref_xd[2] - thd[6])
        # COG x target (Eq. 8), rate-limited; COG height above the support plane (Eq. 7)
        sx = 0.5 * (sole_center * math.cos(alpha) + pts[7, 0] - sole_center * math.sin(th[6]))
        d = sx - targets[0]
        targets[0] += min(max(d, -dmax), dmax)
        targets[1] = targets[2] + targets[0] * math.tan(alpha)
        null_space_vector(qd, Jc, cog, th, k1, gains[3], gains[4], gains[5], gains[6],
                          targets[0], targets[1], 0.5 * math.pi, targets[3], psi)
        joint_accel(Jt, dJdq, xdd_cmd, m, psi, qdd)  # Eq. 5
    # chain -> physical joints, and the DOB's nominal inertias
    arm, scale = consts[2], consts[4]
    for i in range(6):
        k = perm[support, i]
        qdd_phys[k] = sign[i] * qdd[i]
        Jn[k] = scale * (arm + Mdiag[i])
    if m == 0:  # both feet down: the rear ankle may unload, its foot alone is safe for J_n
        Jn[perm[support, 0]] = scale * (arm + consts[3])
    dob_step(qdd_phys, qd_phys, dob_state, Jn, dob_scal)
