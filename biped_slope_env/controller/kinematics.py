"""Link-mass kinematics of the chain from the support sole to the swing sole (paper §2).

The robot is one serial chain (a redundant manipulator) whose base is the support foot:

=====  =======================  ==================================  =====================
link   from -> to               absolute angle                      joint
=====  =======================  ==================================  =====================
0      support sole -> ankle    θ0 = α_s + π/2                      (base)
1      ankle -> knee            θ1 = θ0 + q1                        q1 support ankle
2      knee -> hip              θ2 = θ1 + q2                        q2 support knee
3      hip -> torso top         θ3 = θ2 + q3  (Eq. 10)              q3 support hip
4      hip -> swing knee        θ4 = θ3 + q4 - π                    q4 swing hip
5      swing knee -> ankle      θ5 = θ4 + q5                        q5 swing knee
6      swing ankle -> sole      θ6 = θ5 + q6                        q6 swing ankle
=====  =======================  ==================================  =====================

Angles are absolute, from the forward horizontal, counter-clockwise positive (x forward, y up).
``α_s`` is the support sole's inclination as the controller believes it (its own estimate). With
every q at zero the robot stands straight: torso up (θ3 = π/2), swing foot link down
(θ6 = -π/2, sole level). The frame's origin is the support sole point (under the ankle).

Points (masses at the distal end of each link, Table 1), in this order:
0 support sole, 1 support ankle, 2 support knee, 3 hip, 4 torso top, 5 swing knee,
6 swing ankle, 7 swing sole (the "tip" of the free swing leg).

Physical joints are (hip, knee, ankle) of each leg, measured from the torso outward. The support
leg's are traversed backwards by the chain, so ``q1..q3 = -(ankle, knee, hip)`` of the support
leg and ``q4..q6 = (hip, knee, ankle)`` of the swing leg; ``PERM`` and ``SIGN`` hold that map.

Everything here is scalar planar math compiled with numba and writes into preallocated arrays:
it runs every control tick (0.5 ms).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..params import RobotParams
from .layout import Block

__all__ = ["ChainModel", "ChainState", "chain_kinematics", "kin_views", "model_views", "to_chain",
           "to_physical", "PERM", "SIGN", "N_POINTS", "KIN", "MODEL", "KIN_SIZE"]

N_POINTS = 8

# PERM[s][i]: physical joint index feeding chain joint q_{i+1} when leg s (0 left, 1 right)
# supports; physical order is (L hip, L knee, L ankle, R hip, R knee, R ankle). SIGN[i] is the
# sign of that joint in the chain (the support leg is traversed backwards).
PERM = np.array([[2, 1, 0, 3, 4, 5], [5, 4, 3, 0, 1, 2]], dtype=np.int64)
SIGN = np.array([-1.0, -1.0, -1.0, 1.0, 1.0, 1.0])

# what chain_kinematics computes each tick (a ChainState buffer, one workspace block)
KIN = Block(
    "Kin",
    ("q", 6),  # chain joint angles q1..q6 [rad]
    ("qd", 6),  # chain joint velocities [rad/s]
    ("pts", (N_POINTS, 2)),  # point positions in the support frame [m]
    ("th", 7),  # absolute link angles θ0..θ6 [rad]
    ("thd", 7),  # their rates [rad/s]
    ("Jt", (3, 6)),  # task Jacobian: tip x, tip y, θ6
    ("dJdq", 3),  # J̇ q̇ of the task rows
    ("cog", 2),  # centre of gravity [m]
    ("Jc", (2, 6)),  # COG Jacobian
    ("Mdiag", 6),  # diagonal of the fixed-base link-mass inertia [kg m²]
    ("tipv", 2),  # tip velocity [m/s]
)
KIN_SIZE = KIN.size  # length of a ChainState buffer
Kin = KIN.Views

# the chain as the controller believes it (ChainModel.vec, one workspace block)
MODEL = Block(
    "Model",
    ("lengths", 7),  # links 0..6 [m]
    ("masses", N_POINTS),  # point masses, points 0..7 [kg]
    ("distal_mass", 7),  # mass carried distally by each link, for the COG Jacobian [kg]
    ("total_mass", 1),  # [kg]
)
Model = MODEL.Views
_K0, _K1, _KS = KIN.start, KIN.stop, KIN.shape
_M0, _M1 = MODEL.start, MODEL.stop


@njit(cache=True, inline="always")
def kin_views(buf):
    """A ChainState buffer as ``Kin`` (named views; in Python and in compiled code alike)."""
    return Kin(buf[_K0.q:_K1.q], buf[_K0.qd:_K1.qd], buf[_K0.pts:_K1.pts].reshape(_KS.pts),
               buf[_K0.th:_K1.th], buf[_K0.thd:_K1.thd],
               buf[_K0.Jt:_K1.Jt].reshape(_KS.Jt), buf[_K0.dJdq:_K1.dJdq],
               buf[_K0.cog:_K1.cog], buf[_K0.Jc:_K1.Jc].reshape(_KS.Jc),
               buf[_K0.Mdiag:_K1.Mdiag], buf[_K0.tipv:_K1.tipv])


@njit(cache=True, inline="always")
def model_views(vec):
    """A ChainModel vector as ``Model`` (named views)."""
    return Model(vec[_M0.lengths:_M1.lengths], vec[_M0.masses:_M1.masses],
                 vec[_M0.distal_mass:_M1.distal_mass], vec[_M0.total_mass:_M1.total_mass])


@njit(cache=True, inline="always")
def to_chain(phys, support, perm, sign, out):
    """Physical joint order -> chain order (q1..q6) for support leg ``support``, into ``out``."""
    for i in range(6):
        out[i] = sign[i] * phys[perm[support, i]]


@njit(cache=True, inline="always")
def to_physical(chain, support, perm, sign, out):
    """Chain order (q1..q6) -> physical joint order, into ``out`` (the inverse of to_chain)."""
    for i in range(6):
        out[perm[support, i]] = sign[i] * chain[i]


class ChainModel:
    """Link lengths and point masses of the chain, as the controller believes them.

    ``mass_scale`` lets the controller's model differ from the plant (a mass mismatch).
    """

    def __init__(self, robot: RobotParams, mass_scale: float = 1.0) -> None:
        r = robot
        # link lengths, links 0..6 [m]
        self.lengths = np.array([r.L0_m, r.L1_m, r.L2_m, r.L3_m, r.L2_m, r.L1_m, r.L0_m])
        # point masses, points 0..7 [kg]
        self.masses = mass_scale * np.array(
            [r.sole_mass_kg, r.ankle_mass_kg, r.knee_mass_kg, r.hip_mass_kg,
             r.torso_mass_kg, r.knee_mass_kg, r.ankle_mass_kg, r.sole_mass_kg]
        )
        # mass carried distally by each link (links 0..6), for the COG Jacobian [kg]
        m = self.masses
        self.distal_mass = np.array(
            [m[1:].sum(), m[2:].sum(), m[3:].sum(), m[4], m[5:].sum(), m[6:].sum(), m[7]]
        )
        self.total_mass = float(m.sum())
        self.vec = np.zeros(MODEL.size)
        v = model_views(self.vec)
        v.lengths[:], v.masses[:], v.distal_mass[:] = self.lengths, self.masses, self.distal_mass
        v.total_mass[0] = self.total_mass
        self.armature = r.armature_kgm2
        self.toe_m = r.L7_toe_m
        self.heel_m = r.L8_heel_m
        self.sole_center_m = 0.5 * (r.L7_toe_m - r.L8_heel_m)  # sole centre ahead of the sole point


class ChainState:
    """Preallocated outputs of ``chain_kinematics`` (one instance, reused every tick).

    ``buf`` may be a view into a larger workspace (``gait.py``); by default it is its own.
    """

    def __init__(self, buf: np.ndarray | None = None) -> None:
        self.buf = np.zeros(KIN.size) if buf is None else buf
        self.views = kin_views(self.buf)
        for name in KIN.Views._fields:  # state.q, state.pts, ...: the fields of KIN
            setattr(self, name, getattr(self.views, name))


@njit(cache=True, fastmath=False)
def chain_kinematics(alpha, q_phys, qd_phys, support, perm, sign, mv, k):
    """Positions, absolute angles, tip Jacobian (with J̇q̇), COG and its Jacobian.

    ``q_phys``/``qd_phys`` are the six encoder readings in physical order; ``support`` is the
    support leg (0 left, 1 right); ``mv`` is the ``Model`` (``model_views(ChainModel.vec)``).
    The results are written into ``k``, a ``Kin`` (``kin_views`` of a ``ChainState.buf``).
    """
    q, qd, pts, th, thd = k.q, k.qd, k.pts, k.th, k.thd
    Jt, dJdq, cog, Jc, Mdiag, tipv = k.Jt, k.dJdq, k.cog, k.Jc, k.Mdiag, k.tipv
    lengths, masses, distal_mass = mv.lengths, mv.masses, mv.distal_mass
    total_mass = mv.total_mass[0]
    to_chain(q_phys, support, perm, sign, q)
    to_chain(qd_phys, support, perm, sign, qd)
    # absolute angles (Eq. 10 generalised to the base inclination α_s)
    th[0] = alpha + 0.5 * math.pi
    thd[0] = 0.0
    th[1] = th[0] + q[0]
    th[2] = th[1] + q[1]
    th[3] = th[2] + q[2]
    th[4] = th[3] + q[3] - math.pi
    th[5] = th[4] + q[4]
    th[6] = th[5] + q[5]
    thd[1] = qd[0]
    thd[2] = thd[1] + qd[1]
    thd[3] = thd[2] + qd[2]
    thd[4] = thd[3] + qd[3]
    thd[5] = thd[4] + qd[4]
    thd[6] = thd[5] + qd[5]
    # points: each link starts at its parent point (link 4 starts at the hip, point 3)
    pts[0, 0] = 0.0
    pts[0, 1] = 0.0
    for link in range(7):
        parent = 3 if link == 4 else link
        child = link + 1
        c = math.cos(th[link])
        s = math.sin(th[link])
        pts[child, 0] = pts[parent, 0] + lengths[link] * c
        pts[child, 1] = pts[parent, 1] + lengths[link] * s
    # Jacobians: column j (q_{j+1}) collects links i >= j+1 (θ_i depends on q_1..q_i)
    for r in range(3):
        dJdq[r] = 0.0
        for j in range(6):
            Jt[r, j] = 0.0
    for j in range(6):
        Jc[0, j] = 0.0
        Jc[1, j] = 0.0
        Jt[2, j] = 1.0  # θ6 = α_s + π/2 + q1 + ... + q6 - π
    tipv[0] = 0.0
    tipv[1] = 0.0
    for link in range(1, 7):
        c = math.cos(th[link])
        s = math.sin(th[link])
        vx = -lengths[link] * s  # ∂(L u(θ))/∂θ
        vy = lengths[link] * c
        w = distal_mass[link] / total_mass
        on_tip = link != 3
        for j in range(link):
            Jc[0, j] += w * vx
            Jc[1, j] += w * vy
            if on_tip:
                Jt[0, j] += vx
                Jt[1, j] += vy
        if on_tip:
            w2 = thd[link] * thd[link]
            dJdq[0] -= lengths[link] * c * w2
            dJdq[1] -= lengths[link] * s * w2
            tipv[0] += vx * thd[link]
            tipv[1] += vy * thd[link]
    # centre of gravity (both feet included)
    cx = 0.0
    cy = 0.0
    for k in range(8):
        cx += masses[k] * pts[k, 0]
        cy += masses[k] * pts[k, 1]
    cog[0] = cx / total_mass
    cog[1] = cy / total_mass
    # diagonal of the fixed-base joint-space inertia: Σ m_k |p_k - p_joint|² over distal points
    # (joint j sits at point (1,2,3,3,5,6)[j]; the points from (2,3,4,5,6,7)[j] on move with it)
    for j in range(6):
        jp = (1, 2, 3, 3, 5, 6)[j]
        acc = 0.0
        for k in range((2, 3, 4, 5, 6, 7)[j], 8):
            dx = pts[k, 0] - pts[jp, 0]
            dy = pts[k, 1] - pts[jp, 1]
            acc += masses[k] * (dx * dx + dy * dy)
        Mdiag[j] = acc


def compute(model: ChainModel, state: ChainState, alpha: float, q_phys: np.ndarray,
            qd_phys: np.ndarray, support: int) -> ChainState:
    """Fill ``state`` for encoder readings ``q_phys``, ``qd_phys`` (physical order)."""
    chain_kinematics(alpha, q_phys, qd_phys, support, PERM, SIGN, model_views(model.vec),
                     state.views)
    return state
