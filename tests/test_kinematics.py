"""The controller's link-mass kinematics against MuJoCo's own positions, Jacobians and COM."""

import math

import mujoco
import numpy as np
import pytest

from biped_slope_env.controller.kinematics import PERM, SIGN, ChainModel, ChainState, compute
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.plant import Plant


@pytest.fixture(scope="module")
def plant():
    return Plant(DEFAULT_PARAMS)


def _xz(v):
    return np.array([v[0], v[2]])


def _random_posture(plant, rng):
    d = plant.data
    d.qpos[:] = 0
    d.qpos[0:2] = rng.uniform(-1, 1, 2)
    d.qpos[2] = rng.uniform(-0.5, 0.5)
    d.qpos[plant.jnt_qadr] = rng.uniform(-1.2, 1.2, 6)
    d.qvel[:] = rng.normal(0, 1.0, plant.model.nv)
    mujoco.mj_forward(plant.model, d)


@pytest.mark.parametrize("support", [0, 1])
def test_positions_jacobians_and_cog_match_mujoco(plant, support):
    m, d = plant.model, plant.data
    model, st = ChainModel(DEFAULT_PARAMS.robot), ChainState()
    rng = np.random.default_rng(support)
    sup, sw = "LR"[support], "LR"[1 - support]
    dofs = plant.jnt_vadr
    for _ in range(25):
        _random_posture(plant, rng)
        foot = m.body(f"{sup}_foot").id
        R = d.xmat[foot].reshape(3, 3)
        phi = math.atan2(R[2, 0], R[0, 0])  # true support sole inclination
        compute(model, st, phi, plant.q.copy(), plant.qd.copy(), support)
        base = _xz(d.site_xpos[plant.sole_site[sup]])
        # positions of every point mass (the frame's origin is the support sole point)
        world = [
            base,
            _xz(d.xpos[m.body(f"{sup}_foot").id]),
            _xz(d.xpos[m.body(f"{sup}_shank").id]),
            _xz(d.xpos[m.body("torso").id]),
            _xz(d.xpos[m.body("torso_top").id]),
            _xz(d.xpos[m.body(f"{sw}_shank").id]),
            _xz(d.xpos[m.body(f"{sw}_foot").id]),
            _xz(d.site_xpos[plant.sole_site[sw]]),
        ]
        np.testing.assert_allclose(st.pts, np.array(world) - base, atol=1e-9)
        np.testing.assert_allclose(st.cog, _xz(d.subtree_com[plant.torso_id]) - base, atol=1e-9)
        # Jacobians: MuJoCo's hold the torso; the chain holds the support foot. They differ by
        # the foot's rigid rotation: J_chain = (J_p - J_sole) - perp(p - sole) dφ_foot.
        def jac_site(site):
            jp = np.zeros((3, m.nv))
            mujoco.mj_jacSite(m, d, jp, None, site)
            return jp[[0, 2]][:, dofs]

        jr = np.zeros((3, m.nv))
        mujoco.mj_jacBody(m, d, None, jr, foot)
        dphi = -jr[1, dofs]  # hinge axes are -y
        j_sole = jac_site(plant.sole_site[sup])

        def to_chain(j_point, r, j_sole=j_sole, dphi=dphi):
            j = j_point - j_sole - np.outer([-r[1], r[0]], dphi)
            out = np.zeros((2, 6))
            for i in range(6):
                out[:, i] = SIGN[i] * j[:, PERM[support][i]]
            return out

        np.testing.assert_allclose(st.Jt[:2], to_chain(jac_site(plant.sole_site[sw]), st.pts[7]),
                                   atol=1e-9)
        jc = np.zeros((3, m.nv))
        mujoco.mj_jacSubtreeCom(m, d, jc, plant.torso_id)
        np.testing.assert_allclose(st.Jc, to_chain(jc[[0, 2]][:, dofs], st.cog), atol=1e-9)
        # θ6 row: the swing foot's angle relative to the support foot moves 1:1 with every q
        jr_sw = np.zeros((3, m.nv))
        mujoco.mj_jacBody(m, d, None, jr_sw, m.body(f"{sw}_foot").id)
        rel = -jr_sw[1, dofs] - dphi
        np.testing.assert_allclose([SIGN[i] * rel[PERM[support][i]] for i in range(6)],
                                   st.Jt[2], atol=1e-9)
        # absolute angle of the swing foot link, θ6 = sole inclination - π/2
        Rs = d.xmat[m.body(f"{sw}_foot").id].reshape(3, 3)
        assert math.remainder(st.th[6] - (math.atan2(Rs[2, 0], Rs[0, 0]) - math.pi / 2),
                              2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_tip_velocity_and_jdot_qdot():
    """J q̇ is the tip velocity, and J̇ q̇ matches a finite difference along q̇."""
    model, st = ChainModel(DEFAULT_PARAMS.robot), ChainState()
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, qd = rng.uniform(-1, 1, 6), rng.normal(0, 1, 6)
        compute(model, st, 0.1, q, qd, 1)
        J, v, dJdq = st.Jt.copy(), st.tipv.copy(), st.dJdq.copy()
        np.testing.assert_allclose(J[:2] @ st.qd, v, atol=1e-12)
        eps = 1e-6
        compute(model, st, 0.1, q + eps * qd, qd, 1)
        Jp = st.Jt.copy()
        compute(model, st, 0.1, q - eps * qd, qd, 1)
        Jm = st.Jt.copy()
        fd = ((Jp - Jm) / (2 * eps)) @ (SIGN * qd[PERM[1]])  # q̇ in chain order
        np.testing.assert_allclose(dJdq[:2], fd[:2], atol=1e-6)
