"""Each controller module against its own equation, apart from the walking golden master; and the
workspace's named layout against its declarations."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from biped_slope_env.controller import command, dob, gait, inclinometer, kinematics, layout
from biped_slope_env.controller.gains import Gain, write_gains
from biped_slope_env.controller.kinematics import ChainModel, ChainState, compute
from biped_slope_env.controller.nullspace import (
    TH3_D,
    Target,
    joint_accel,
    null_space_vector,
)
from biped_slope_env.controller.slope import Arc, arc_reference, arc_start, slope_from_foot_angle
from biped_slope_env.controller.trajectory import nominal_tip, rotate, swing_reference
from biped_slope_env.controller.walker import Walker
from biped_slope_env.params import DEFAULT_PARAMS, TUNABLE_GAINS, Gains

MODEL = ChainModel(DEFAULT_PARAMS.robot)


def _pose(rng, support=1):
    """A random bent posture of the chain, with joint velocities (physical order in)."""
    q = rng.uniform(-0.6, 0.6, 6)
    qd = rng.normal(0.0, 1.0, 6)
    state = ChainState()
    compute(MODEL, state, rng.uniform(-0.2, 0.2), q, qd, support)
    return state, q, qd


# --- the layout: every views function is its block's declaration --------------------------
@pytest.mark.parametrize("block, views, extra", [
    (kinematics.KIN, kinematics.kin_views, 0),
    (kinematics.MODEL, kinematics.model_views, 0),
    (command.SCRATCH, command.scratch_views, 0),
    (gait.WORKSPACE, gait.workspace_views, 5),
])
def test_views_are_the_declared_blocks(block, views, extra):
    layout.check_views(block, views, extra)


def test_a_views_function_that_misses_its_declaration_is_named():
    """A views function whose field starts one entry late, or copies, is a ``LayoutError``
    naming the block and the field (not a bare assertion, gone under ``python -O``)."""
    block = layout.Block("Two", ("a", 2), ("b", (2, 2)))

    def shifted(buf):
        return block.Views(buf[1:3], buf[2:6].reshape(2, 2))

    def copied(buf):
        return block.Views(buf[0:2], buf[2:6].reshape(2, 2).copy())

    layout.check_views(block, lambda buf: block.Views(buf[0:2], buf[2:6].reshape(2, 2)))
    with pytest.raises(layout.LayoutError, match=r"Two\.a: not entries 0 to 1"):
        layout.check_views(block, shifted)
    with pytest.raises(layout.LayoutError, match=r"Two\.b: a copy"):
        layout.check_views(block, copied)


def test_a_gain_is_followed_by_name_from_params_to_the_workspace():
    names = [f.name for f in dataclasses.fields(Gains)]
    assert [g.name for g in Gain] == [n for n in names if n != "dob_cutoff_rad_s"]
    assert set(TUNABLE_GAINS) <= {g.name for g in Gain}
    w = Walker(DEFAULT_PARAMS)
    w.set_gains(dataclasses.replace(DEFAULT_PARAMS.gains, k4=123.0))
    assert w._w.gains[Gain.k4] == 123.0 and w._w.gains[Gain.k5] == DEFAULT_PARAMS.gains.k5
    block = np.zeros(len(Gain))
    write_gains(block, Gains(k2=7.0))
    assert block[Gain.k2] == 7.0


# --- Eq. 5-12: the null-space term -------------------------------------------------------
def test_null_space_term_does_not_disturb_the_task():
    """Eq. 5: whatever ψ, J q̈ + J̇q̇ = ẍ_cmd on the task rows; ψ only moves the null space."""
    rng = np.random.default_rng(0)
    for m in (2, 3):
        st, _, _ = _pose(rng)
        xdd = rng.normal(0.0, 1.0, 6)
        outs = []
        for _ in range(2):
            psi, qdd = rng.normal(0.0, 5.0, 6), np.zeros(6)
            joint_accel(st.Jt, st.dJdq, xdd, m, psi, qdd)
            # exact but for the damping of J Jᵀ (nullspace.DAMPING, 1e-8 m²)
            np.testing.assert_allclose(st.Jt[:m] @ qdd + st.dJdq[:m], xdd[:m], rtol=1e-4,
                                       atol=1e-5)
            outs.append(qdd)
        np.testing.assert_allclose(st.Jt[:m] @ (outs[0] - outs[1]), 0.0, atol=1e-4)
        assert np.linalg.norm(outs[0] - outs[1]) > 1.0  # ... and ψ did move it


def test_psi_is_the_descent_direction_of_the_performance_functions():
    """Eq. 6-12: ψ = -k1 q̇ - Σ k_i ∂φ_i/∂q, checked against finite differences of
    φ_cogy, φ_cogx, φ_3rd and φ_6th computed from the kinematics alone."""
    rng = np.random.default_rng(1)
    support = 1
    st, q_phys, qd_phys = _pose(rng, support)
    alpha = float(st.th[0] - 0.5 * math.pi)
    gains = np.zeros(len(Gain))
    for g, v in (("k1", 2.0), ("k2", 3.0), ("k3", 5.0), ("k4", 7.0), ("k5", 11.0)):
        gains[Gain[g]] = v
    targets = np.zeros(len(Target))
    targets[Target.sx_d], targets[Target.sy_d], targets[Target.th6_d] = 0.02, 0.33, -1.4
    psi = np.zeros(6)
    null_space_vector(st.views, gains, targets, psi)

    def phi(qc):  # Σ k_i φ_i at chain angles qc
        q = np.zeros(6)
        q[kinematics.PERM[support]] = kinematics.SIGN * qc
        s = compute(MODEL, ChainState(), alpha, q, qd_phys, support)
        return (gains[Gain.k2] * (targets[Target.sy_d] - s.cog[1]) ** 2
                + gains[Gain.k3] * (targets[Target.sx_d] - s.cog[0]) ** 2
                + gains[Gain.k4] * (TH3_D - s.th[3]) ** 2
                + gains[Gain.k5] * (targets[Target.th6_d] - s.th[6]) ** 2)

    qc, h = st.q.copy(), 1e-6
    grad = np.array([(phi(qc + h * e) - phi(qc - h * e)) / (2 * h) for e in np.eye(6)])
    np.testing.assert_allclose(psi, -gains[Gain.k1] * st.qd - grad, rtol=1e-5, atol=1e-6)


# --- Eq. 2-3 and 20: the swing reference -------------------------------------------------
def test_eq20_rotates_the_eq2_3_trajectory_by_the_support_plane():
    D, H, T = 0.2, 0.05, 3.0
    alpha = math.radians(7.18)
    ref = np.zeros((3, 3))
    for tau, (x_exp, y_exp) in ((1.0, (D / T * 1.0 - D / 2, None)), (T / 2, (0.0, H)),
                                (T, (D / 2, 0.0))):
        # blend over (blend_s = 0): Eq. 2-3, rotated counter-clockwise by α (Eq. 20)
        th6_d = swing_reference(tau, D, H, T, 0.02, 0.0, alpha, 0.0, 0.0, 0.0,
                                ref[0], ref[1], ref[2])
        x, y, *_ = nominal_tip(tau, D, H, T, 0.02)
        assert x == pytest.approx(x_exp) and (y_exp is None or y == pytest.approx(y_exp))
        c, s = math.cos(alpha), math.sin(alpha)
        np.testing.assert_allclose(ref[0, :2], (c * x - s * y, s * x + c * y), atol=1e-12)
        assert th6_d == pytest.approx(alpha - 0.5 * math.pi)  # the sole along the slope
    assert rotate(math.pi / 2, 1.0, 0.0) == pytest.approx((0.0, 1.0))  # counter-clockwise


# --- Eq. 13-19: the arched reference and the estimate ---------------------------------------
def test_arc_rotates_the_sole_about_the_touching_toe_at_omega_ref():
    toe, heel, omega = 0.16, 0.08, 0.4
    th6 = -0.5 * math.pi + 0.1  # sole pitched 0.1 rad toe-up: the toe touched first
    arc = np.zeros(len(Arc))
    arc_start(arc, 1.0, 0.2, 0.01, th6, 5.0, toe, heel, omega)
    c = np.array([arc[Arc.cx], arc[Arc.cy]])
    np.testing.assert_allclose(c, (0.2 + toe * math.cos(0.1), 0.01 + toe * math.sin(0.1)))
    for t in (5.0, 5.1, 5.2):
        x, y, th, xd, yd, thd, *_ = arc_reference(arc, t)
        assert math.hypot(x - c[0], y - c[1]) == pytest.approx(toe)  # the toe stays put
        assert th == pytest.approx(th6 + omega * (t - 5.0)) and thd == omega  # Eq. 17-18
        # the sole point moves on the circle about the toe: velocity ⟂ radius
        assert (x - c[0]) * xd + (y - c[1]) * yd == pytest.approx(0.0, abs=1e-12)


def test_eq19_reads_the_swing_soles_true_inclination():
    """MuJoCo poses the robot; from the encoders and the support sole's true inclination,
    Eq. 19 gives the swing sole's true inclination (MuJoCo's own body frame)."""
    import mujoco

    from biped_slope_env.plant import Plant

    plant = Plant(DEFAULT_PARAMS)
    m, d = plant.model, plant.data
    rng = np.random.default_rng(2)
    st = ChainState()
    for support in (0, 1):
        for _ in range(5):
            d.qpos[:] = 0.0
            d.qpos[2] = rng.uniform(-0.3, 0.3)
            d.qpos[plant.jnt_qadr] = rng.uniform(-0.8, 0.8, 6)
            mujoco.mj_forward(m, d)

            def incl(side):
                R = d.xmat[m.body(f"{side}_foot").id].reshape(3, 3)
                return math.atan2(R[2, 0], R[0, 0])

            compute(MODEL, st, incl("LR"[support]), plant.q.copy(), np.zeros(6), support)
            assert slope_from_foot_angle(st.th[6]) == pytest.approx(incl("LR"[1 - support]),
                                                                    abs=1e-9)


# --- the disturbance observer ------------------------------------------------------------
def test_dob_recovers_a_constant_disturbance_and_holds_the_command():
    """A unit inertia pushed by a constant torque d: τ̂ → -d and q̈ → q̈_cmd."""
    dt, J, d = 0.0005, 0.05, np.array([1.5, -2.0, 0.3, 0.0, 4.0, -0.7])
    obs = dob.DisturbanceObserver(300.0, dt, np.full(6, 100.0))
    qd = np.zeros(6)
    obs.reset(qd)
    qdd_cmd, Jn = np.full(6, 0.2), np.full(6, J)
    for _ in range(2000):  # 1 s
        dob.dob_step(qdd_cmd, qd, obs.state, Jn, obs.scal)
        qd = qd + dt * (obs.tau + d) / J  # the plant
    np.testing.assert_allclose(obs.tau_hat, -d, rtol=1e-6, atol=1e-9)  # τ̂ cancels d
    np.testing.assert_allclose((obs.tau + d) / J, qdd_cmd, atol=1e-6)


# --- the inclinometer ----------------------------------------------------------------------
@pytest.mark.parametrize("delta_deg", [0.0, 3.0, -8.0])
def test_inclinometer_recovers_gravity_from_a_static_swing_leg(delta_deg):
    """Holding torques of the swing joints from the potential energy's gradient (finite
    differences of the kinematics, not the inclinometer's lever arms), in a frame rotated by Δ
    from the true one: the inclinometer reads Δ with a scale of 1."""
    rng = np.random.default_rng(3)
    support, delta = 1, math.radians(delta_deg)
    st, q_phys, _ = _pose(rng, support)
    alpha = float(st.th[0] - 0.5 * math.pi)
    zero = np.zeros(6)
    compute(MODEL, st, alpha, q_phys, zero, support)  # at rest

    def potential(qc):
        q = np.zeros(6)
        q[kinematics.PERM[support]] = kinematics.SIGN * qc
        s = compute(MODEL, ChainState(), alpha, q, zero, support)
        y_true = s.pts[:, 0] * math.sin(delta) + s.pts[:, 1] * math.cos(delta)
        return inclinometer.GRAVITY * float(MODEL.masses @ y_true)

    qc, h = st.q.copy(), 1e-6
    tau = np.array([(potential(qc + h * e) - potential(qc - h * e)) / (2 * h)
                    for e in np.eye(6)])
    err, scale = inclinometer.swing_gravity_error(st.views, kinematics.model_views(MODEL.vec),
                                                  tau, np.zeros(6), 0.0)
    assert err == pytest.approx(delta, abs=1e-6) and scale == pytest.approx(1.0, abs=1e-6)
