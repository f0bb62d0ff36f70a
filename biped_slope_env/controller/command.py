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

It is one call so that the per-tick cost stays close to the physics' own; the equations stay in
their own functions, which this one only sequences. """

from __future__ import annotations

import math

from numba import njit

from .dob import dob_step
from .gains import Gain
from .kinematics import to_physical
from .layout import Block, fields
from .nullspace import Target, joint_accel, null_space_vector

__all__ = ["joint_command", "Const", "SCRATCH", "scratch_views"]

# constants of one walker that the command needs (a workspace block)
Const = fields("Const", (
    "sole_center_m",  # sole centre ahead of the sole point [m]
    "cog_step_m",  # the COG-x target moves at most this per tick [m]
    "armature_kgm2",  # motor armature [kg m²]
    "foot_inertia_kgm2",  # a foot alone about its ankle [kg m²]
    "dob_inertia_scale",  # the DOB's nominal inertias / the model's (a mismatch condition)
))

# per-tick intermediate vectors (a workspace block)
SCRATCH = Block("Scratch", ("xdd_cmd", 6), ("psi", 6), ("qdd", 6), ("qdd_phys", 6), ("Jn", 6))
Scratch = SCRATCH.Views
_S0, _S1 = SCRATCH.start, SCRATCH.stop


@njit(cache=True, inline="always")
def scratch_views(buf):
    """A scratch block as ``Scratch``: ẍ_cmd, ψ, q̈_cmd (chain), q̈_cmd (physical), J_n."""
    return Scratch(buf[_S0.xdd_cmd:_S1.xdd_cmd], buf[_S0.psi:_S1.psi], buf[_S0.qdd:_S1.qdd],
                   buf[_S0.qdd_phys:_S1.qdd_phys], buf[_S0.Jn:_S1.Jn])


@njit(cache=True, inline="always")
def joint_command(m, support, alpha, kin, w, perm, qd_phys):
    """Torques for this tick, written into the DOB's ``tau`` row.

    ``kin``: this tick's ``Kin``; ``w``: the walker's ``Workspace`` (``gait.WORKSPACE``), of
    which it reads ``ref`` (rows x, ẋ, ẍ of the task reference), ``gains``, ``consts``,
    ``sign`` and updates ``targets`` (sx_d, sy_d), ``scratch``, ``dob_state`` and ``dob_scal``.
    """
    pts, th, thd, tipv, Mdiag = kin.pts, kin.th, kin.thd, kin.tipv, kin.Mdiag
    ref_x, ref_xd, ref_xdd = w.ref[0], w.ref[1], w.ref[2]
    gains, targets, consts = w.gains, w.targets, w.consts
    sc = scratch_views(w.scratch)
    xdd_cmd, psi, qdd = sc.xdd_cmd, sc.psi, sc.qdd
    Kp, Kv, k1 = gains[Gain.Kp], gains[Gain.Kv], gains[Gain.k1]
    if m == 0:  # double support: damp every joint, no servo on the closed chain
        for j in range(6):
            qdd[j] = -k1 * kin.qd[j]
    else:
        # Eq. 4 on the task rows
        xdd_cmd[0] = ref_xdd[0] + Kp * (ref_x[0] - pts[7, 0]) + Kv * (ref_xd[0] - tipv[0])
        xdd_cmd[1] = ref_xdd[1] + Kp * (ref_x[1] - pts[7, 1]) + Kv * (ref_xd[1] - tipv[1])
        if m == 3:
            xdd_cmd[2] = ref_xdd[2] + Kp * (ref_x[2] - th[6]) + Kv * (ref_xd[2] - thd[6])
        # COG x target (Eq. 8), rate-limited; COG height above the support plane (Eq. 7)
        sole_center, dmax = consts[Const.sole_center_m], consts[Const.cog_step_m]
        sx = 0.5 * (sole_center * math.cos(alpha) + pts[7, 0] - sole_center * math.sin(th[6]))
        sx = max(sx, targets[Target.sx_min])  # the weight transfer's bound
        d = sx - targets[Target.sx_d]
        targets[Target.sx_d] += min(max(d, -dmax), dmax)
        dh = targets[Target.h_drop_d] - targets[Target.h_drop]
        targets[Target.h_drop] += min(max(dh, -dmax), dmax)
        targets[Target.sy_d] = (targets[Target.h0] - targets[Target.h_drop]
                                + targets[Target.sx_d] * math.tan(alpha))
        null_space_vector(kin, gains, targets, psi)
        joint_accel(kin.Jt, kin.dJdq, xdd_cmd, m, psi, qdd)  # Eq. 5
    # chain -> physical joints, and the DOB's nominal inertias
    arm, scale = consts[Const.armature_kgm2], consts[Const.dob_inertia_scale]
    to_physical(qdd, support, perm, w.sign, sc.qdd_phys)
    for i in range(6):
        sc.Jn[perm[support, i]] = scale * (arm + Mdiag[i])
    if m == 0:  # both feet down: the rear ankle may unload, its foot alone is safe for J_n
        sc.Jn[perm[support, 0]] = scale * (arm + consts[Const.foot_inertia_kgm2])
    dob_step(sc.qdd_phys, qd_phys, w.dob_state, sc.Jn, w.dob_scal)
