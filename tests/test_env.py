"""BipedSlope-v0: Gymnasium and SB3 conventions, the zero action, determinism, no leaks."""

import pathlib

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import biped_slope_env  # noqa: F401  (registers BipedSlope-v0)
from agents.harness.workers import START_METHOD
from agents.training.config import load_config
from biped_slope_env.env import (
    CONTROLLER_OBSERVATION_STRUCTURE,
    OBS_SIZE,
    OBSERVATION_STRUCTURE,
    REWARD_TERMS,
    observation_field,
)
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.simulation import Simulation
from biped_slope_env.terrain import Terrain, slope_set

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _rollout(env, n, seed=0, options=None, actions=None):
    obs, info = env.reset(seed=seed, options=options)
    out = [obs]
    for i in range(n):
        a = np.zeros(6, np.float32) if actions is None else actions[i]
        obs, r, term, trunc, info = env.step(a)
        out.append(obs)
        if term or trunc:
            break
    return np.array(out)


def test_registration_both_ways():
    assert gym.make("BipedSlope-v0").spec.max_episode_steps is None  # the env's own time limit
    env = gym.make("biped_slope_env:BipedSlope-v0")
    assert env.observation_space.shape == (OBS_SIZE,)
    assert env.action_space.shape == (6,) and env.action_space.dtype == np.float32


def test_gymnasium_and_sb3_checkers_pass():
    """Both checkers, as the README runs them: Gymnasium's with its render check too (headless,
    the env offers only the render modes this machine can draw: rgb_array with EGL)."""
    import warnings

    from stable_baselines3.common.env_checker import check_env as sb3_check

    for kwargs in ({}, {"controller_obs": True, "step_obs": True}):
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # any warning of either checker fails the test
            check_env(gym.make("BipedSlope-v0", **kwargs).unwrapped)
            sb3_check(gym.make("BipedSlope-v0", **kwargs).unwrapped, warn=True)
        space = gym.make("BipedSlope-v0", **kwargs).observation_space
        assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))


def test_zero_action_is_exactly_the_standalone_controller():
    terrain = [(0.22, 7.18)]
    env = gym.make("BipedSlope-v0").unwrapped
    env.reset(seed=3, options={"terrain": terrain})
    sim = Simulation(DEFAULT_PARAMS, Terrain(terrain))
    for _ in range(60):  # 6 s: settle, lift-off and most of a swing
        env.step(np.zeros(6, np.float32))
        sim.run(env.n_ticks)
        np.testing.assert_array_equal(env.sim.plant.data.qpos, sim.plant.data.qpos)
        assert sim.time == sim.plant.data.time  # the robot's clock is the simulator's, exactly
        np.testing.assert_array_equal(env.sim.plant.data.qvel, sim.plant.data.qvel)


def test_same_seed_same_episode_bit_for_bit():
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (40, 6)).astype(np.float32)
    a = _rollout(gym.make("BipedSlope-v0"), 40, seed=7, actions=actions)
    b = _rollout(gym.make("BipedSlope-v0"), 40, seed=7, actions=actions)
    np.testing.assert_array_equal(a, b)
    c = _rollout(gym.make("BipedSlope-v0", payload_kg=(0, 5)), 5, seed=8)
    d = _rollout(gym.make("BipedSlope-v0", payload_kg=(0, 5)), 5, seed=9)
    assert not np.array_equal(c, d)


@pytest.mark.slow
def test_vector_envs_sync_async_and_subproc():
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    ref = [_rollout(gym.make("BipedSlope-v0"), 15, seed=s) for s in (11, 12)]
    for mode in ("sync", "async"):
        # the module-qualified id imports the package in each worker process
        # (async: workers started as every pool of the project is, never forked)
        venv = gym.make_vec("biped_slope_env:BipedSlope-v0", num_envs=2, vectorization_mode=mode,
                            vector_kwargs={"context": START_METHOD} if mode == "async" else {})
        obs, _ = venv.reset(seed=[11, 12])
        traj = [obs]
        for _ in range(15):
            obs, *_ = venv.step(np.zeros((2, 6), np.float32))
            traj.append(obs)
        venv.close()
        traj = np.array(traj)
        for i in range(2):
            np.testing.assert_array_equal(traj[:, i], ref[i])
    venv = make_vec_env("biped_slope_env:BipedSlope-v0", n_envs=2, seed=11,
                        vec_env_cls=SubprocVecEnv, vec_env_kwargs={"start_method": START_METHOD})
    # every vector env of the project is started as its pools are, never forked
    assert {type(p).__name__ for p in venv.processes} <= {"ForkServerProcess", "SpawnProcess"}
    obs = venv.reset()
    np.testing.assert_array_equal(obs[0], ref[0][0])
    np.testing.assert_array_equal(obs[1], ref[1][0])
    for k in range(15):
        obs, *_ = venv.step(np.zeros((2, 6), np.float32))
        np.testing.assert_array_equal(obs[0], ref[0][k + 1])
    venv.close()


def test_slope_is_unknown_until_the_robot_touches_it():
    """Two grounds that differ only beyond x = 0.55 give identical observations until a foot
    reaches that far; afterwards they differ (the robot does feel the slope)."""
    x0 = 0.55
    env = gym.make("BipedSlope-v0").unwrapped
    trajs, reach = [], []
    for angle in (9.0, -8.0):
        obs, _ = env.reset(seed=0, options={"terrain": [(x0, angle)]})
        t, first = [obs], None
        for k in range(200):
            obs, *_ = env.step(np.zeros(6, np.float32))
            t.append(obs)
            p = env.sim.plant
            toe = max(p.sole_point(s)[0] for s in "LR") + DEFAULT_PARAMS.robot.L7_toe_m
            if first is None and toe >= x0 - 0.005:
                first = k + 1
        trajs.append(np.array(t))
        reach.append(first)
    n = min(reach)
    assert n > 50  # it takes a few steps to get there
    np.testing.assert_array_equal(trajs[0][:n], trajs[1][:n])
    assert not np.array_equal(trajs[0], trajs[1])


def test_reward_terms_sum_to_the_reward_and_info_is_complete():
    env = gym.make("BipedSlope-v0")
    env.reset(seed=1)
    rng = np.random.default_rng(1)
    for _ in range(30):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        assert r == pytest.approx(sum(info[f"reward_{t}"] for t in REWARD_TERMS), abs=1e-12)
        for key in ("slope_estimate_deg", "true_slope_deg", "fallen", "distance_m",
                    "steps_completed", "gains"):
            assert key in info
        assert np.all(np.isfinite(obs))


def test_gains_follow_the_action_multiplicatively():
    env = gym.make("BipedSlope-v0").unwrapped
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1, -1, 0, 0.5, 0, -0.5], np.float32))
    g = DEFAULT_PARAMS.gains
    assert info["gains"]["k1"] == pytest.approx(4 * g.k1)
    assert info["gains"]["k2"] == pytest.approx(g.k2 / 4)
    assert info["gains"]["k4"] == pytest.approx(2 * g.k4)
    assert info["gains"]["omega_ref_rad_s"] == pytest.approx(g.omega_ref_rad_s / 2)
    assert env.sim.walker.gains.k1 == pytest.approx(4 * g.k1)


def test_rendered_frame_shows_robot_and_ground():
    import mujoco

    env = gym.make("BipedSlope-v0", render_mode="rgb_array", width=320, height=240).unwrapped
    env.reset(seed=0, options={"terrain": [(0.22, 7.18)]})
    for _ in range(5):
        env.step(np.zeros(6, np.float32))
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.std() > 5
    # which geoms are in view: robot bodies and the ground
    seg = mujoco.Renderer(env.sim.plant.model, 240, 320)
    seg.enable_segmentation_rendering()
    seg.update_scene(env.sim.plant.data, env._pictures._cam)
    ids = set(np.unique(seg.render()[..., 0]))
    m = env.sim.plant.model
    robot = {g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] == m.body("torso").id}
    assert ids & robot, "robot not in frame"
    assert m.geom("ground_0").id in ids or m.geom("ground_1").id in ids
    seg.close()
    env.close()


def test_observation_fields_hold_what_their_names_say():
    """The structure is what the env builds (as Gymnasium's MuJoCo v5 envs check theirs)."""
    env = gym.make("BipedSlope-v0", slope_set="paper", controller_obs=True)
    env.reset(seed=0)
    a = np.array([0.1, -0.2, 0.3, -0.4, 0.5, -0.6], np.float32)
    for _ in range(25):  # into the first swing
        obs, *_ = env.step(a)
    sim = env.unwrapped.sim
    w, p = sim.walker, sim.plant
    f = lambda name: observation_field(obs, name)  # noqa: E731
    np.testing.assert_array_equal(f("joint_angles_rad"), p.q.astype(np.float32))
    np.testing.assert_array_equal(f("joint_velocities_rad_s"), p.qd.astype(np.float32))
    np.testing.assert_array_equal(f("touch"), p.touch > w.touch_threshold)
    assert f("support_leg")[0] == w.support
    assert f("phase").tolist() == [float(i == int(w.phase)) for i in range(4)]
    assert f("slope_estimate_rad")[0] == np.float32(w.alpha)
    e = np.float32(w.tracking_errors())
    np.testing.assert_array_equal(np.concatenate([f("tip_error_m"), f("cog_error_m"),
                                                  f("torso_error_rad"), f("foot_error_rad")]), e)
    np.testing.assert_array_equal(f("gains_log_ratio"), a)
    assert f("step_period_s")[0] == np.float32(w.params.gait.T_s)
    # every entry belongs to exactly one field
    names = [*OBSERVATION_STRUCTURE, *CONTROLLER_OBSERVATION_STRUCTURE]
    assert sum(f(n).size for n in names) == obs.size == env.observation_space.shape[0]


def test_controller_obs_appends_what_the_controller_knows_and_changes_nothing_else():
    plain = gym.make("BipedSlope-v0", slope_set="paper", step_period_s=2.0)
    extra = gym.make("BipedSlope-v0", slope_set="paper", step_period_s=2.0, controller_obs=True)
    assert extra.observation_space.shape == (OBS_SIZE + 7,)
    o1, _ = plain.reset(seed=0)
    o2, _ = extra.reset(seed=0)
    zero = np.zeros(6, np.float32)
    for _ in range(15):
        o1, *_ = plain.step(zero)
        o2, *_ = extra.step(zero)
        np.testing.assert_array_equal(o1, o2[:OBS_SIZE])  # the same episode, bit for bit
    assert o2[OBS_SIZE] == 2.0  # the controller's own gait period T [s]
    w = extra.unwrapped.sim.walker
    np.testing.assert_allclose(o2[OBS_SIZE + 1:], w.dob.tau_hat / w.dob.limits, rtol=1e-6)
    assert np.any(o2[OBS_SIZE + 1:] != 0.0) and np.all(np.abs(o2[OBS_SIZE + 1:]) <= 1.5)
    with pytest.raises(ValueError, match="controller_obs"):
        gym.make("BipedSlope-v0", controller_obs="yes")


def test_train_angle_deg_widens_the_random_terrains_and_val_but_not_test():
    env = gym.make("BipedSlope-v0", train_angle_deg=(-20.0, 30.0)).unwrapped
    angles = []
    for seed in range(40):
        env.reset(seed=seed)
        angles += [a for _, a in env.sim.plant.terrain.segments]
    assert -20.0 <= min(angles) and max(angles) <= 30.0 and max(angles) > 20.0
    val = gym.make("BipedSlope-v0", slope_set="val", train_angle_deg=(-20.0, 30.0)).unwrapped
    assert [t.segments for t in val._terrains] == [
        t.segments for t in slope_set("val", angle_deg=(-20.0, 30.0))]
    test = gym.make("BipedSlope-v0", slope_set="test", train_angle_deg=(-20.0, 30.0)).unwrapped
    assert [t.segments for t in test._terrains] == [t.segments for t in slope_set("test")]


@pytest.mark.parametrize("config", sorted((ROOT / "agents" / "configs").glob("*.yml")),
                         ids=lambda p: p.name)
def test_every_shipped_config_makes_a_working_env(config):
    """Each agents/configs/*.yml loads and its env_kwargs make an env that steps."""
    cfg = load_config(config)
    env = gym.make("BipedSlope-v0", **cfg["env_kwargs"])
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, reward, *_ = env.step(np.zeros(6, np.float32))
    assert np.isfinite(reward) and env.observation_space.contains(obs)


def test_step_decisions_one_per_landing_with_the_same_physics():
    """decision="step": one decision per gait step; with the zero action the walk is the same
    episode as with decisions every 0.1 s (the landings at the same times)."""
    kw = dict(slope_set="paper", course_steps=4)
    per_step = gym.make("BipedSlope-v0", decision="step", **kw)
    per_period = gym.make("BipedSlope-v0", **kw)
    per_step.reset(seed=0)
    per_period.reset(seed=0)
    n = 0
    while True:
        _, _, term, trunc, info = per_step.step(np.zeros(6, np.float32))
        n += 1
        assert info["steps_completed"] == n or term or trunc  # each decision lands one step
        if term or trunc:
            break
    while True:
        *_, term2, trunc2, info2 = per_period.step(np.zeros(6, np.float32))
        if term2 or trunc2:
            break
    assert n == 4 and info["steps_completed"] == info2["steps_completed"] == 4
    t_step = [r.t_land_s for r in per_step.unwrapped.sim.walker.records]
    t_period = [r.t_land_s for r in per_period.unwrapped.sim.walker.records]
    assert t_step == t_period
    with pytest.raises(ValueError, match="decision"):
        gym.make("BipedSlope-v0", decision="landing")


def test_arc_decisions_add_one_at_the_start_of_the_arc_with_the_same_physics():
    """decision="arc": a decision at each landing and one when an arc starts (the first period
    in it); with the zero action the landings are those of decisions every 0.1 s, and a step
    is one decision or two."""
    kw = dict(slope_set="paper", course_steps=4)
    arc = gym.make("BipedSlope-v0", decision="arc", **kw)
    per_period = gym.make("BipedSlope-v0", **kw)
    arc.reset(seed=0)
    per_period.reset(seed=0)
    ends = []
    while True:
        *_, term, trunc, info = arc.step(np.zeros(6, np.float32))
        ends.append((info["steps_completed"], info["phase"]))
        if term or trunc:
            break
    while True:
        *_, term2, trunc2, _ = per_period.step(np.zeros(6, np.float32))
        if term2 or trunc2:
            break
    t_arc = [r.t_land_s for r in arc.unwrapped.sim.walker.records]
    assert t_arc == [r.t_land_s for r in per_period.unwrapped.sim.walker.records]
    in_arc = [e for e in ends if e[1] == "arc"]
    assert in_arc, "the paper's slope has early contacts: some decision must end in the arc"
    assert len(ends) == 4 + len(in_arc)  # one per landing, one per arc
    for (n0, p0), (n1, _) in zip(ends, ends[1:], strict=False):
        assert n1 - n0 == 1 if p0 == "arc" else n1 - n0 <= 1  # after an arc decision, a landing


def test_success_is_rewarded_terminated_and_a_stall_is_penalised():
    kw = dict(slope_set="paper", course_steps=2, decision="step", terminate_on_success=True,
              reward_weights={"success": 50.0, "stall": 30.0})
    env = gym.make("BipedSlope-v0", **kw)
    env.reset(seed=0)
    while True:
        _, r, term, trunc, info = env.step(np.zeros(6, np.float32))
        if term or trunc:
            break
    assert term and not trunc and info["is_success"] and info["reward_success"] == 50.0
    stall = gym.make("BipedSlope-v0", **{**kw, "time_limit_s": 4.0})  # too short for 2 steps
    stall.reset(seed=0)
    while True:
        _, r, term, trunc, info = stall.step(np.zeros(6, np.float32))
        if term or trunc:
            break
    assert trunc and not term and not info["is_success"] and info["reward_stall"] == -30.0
    assert r == pytest.approx(sum(info[f"reward_{t}"] for t in REWARD_TERMS), abs=1e-12)


def test_step_obs_says_what_the_last_step_taught():
    env = gym.make("BipedSlope-v0", slope_set="paper", controller_obs=True, step_obs=True,
                   decision="step", course_steps=3)
    obs, _ = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape
    assert np.all(observation_field(obs, "last_contact") == 0)
    obs, *_ = env.step(np.zeros(6, np.float32))
    rec = env.unwrapped.sim.walker.records[-1]
    contact = observation_field(obs, "last_contact")
    assert contact[("flat", "toe", "heel").index(rec.first_contact)] == 1.0 and contact.sum() == 1
    assert 0 < observation_field(obs, "step_cog_rms_m")[0] < 0.05
    assert observation_field(obs, "course_progress")[0] == pytest.approx(1 / 3)
    assert observation_field(obs, "estimate_change_rad")[0] == pytest.approx(
        env.unwrapped.sim.walker.alpha, abs=1e-9)  # from 0 on the flat start
    with pytest.raises(ValueError, match="step_obs"):
        gym.make("BipedSlope-v0", step_obs=True)  # needs controller_obs


def test_the_environment_page_is_the_docstring_rendered():
    """``docs/environment.md`` is ``python -m biped_slope_env.environment_page``'s output: the env's
    tables have one copy, its docstring."""
    from biped_slope_env.environment_page import environment_markdown

    assert (ROOT / "docs" / "environment.md").read_text() == environment_markdown()


@pytest.mark.parametrize("how", ["pickle", "deepcopy", "cloudpickle"])
def test_a_copied_env_steps_bit_identically_to_the_original(how):
    import copy
    import pickle

    import cloudpickle

    env = gym.make("BipedSlope-v0", step_period_s=(1.0, 3.0), payload_kg=(0, 5),
                   encoder_noise_rad=0.002, controller_obs=True, step_obs=True)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for a in rng.uniform(-1, 1, (20, 6)):
        env.step(a)
    copied = {"pickle": lambda e: pickle.loads(pickle.dumps(e)), "deepcopy": copy.deepcopy,
              "cloudpickle": lambda e: cloudpickle.loads(cloudpickle.dumps(e))}[how](env)
    actions = rng.uniform(-1, 1, (40, 6))

    def walk(e):
        out = []
        for a in actions:
            obs, r, term, trunc, info = e.step(a)
            out.append((obs.tobytes(), r, term, trunc, info["distance_m"], info["time_s"]))
            if term or trunc:
                break
        return out

    original = walk(env)  # first: a copy sharing any state with it would then diverge
    assert walk(copied) == original
    assert np.array_equal(env.reset(seed=5)[0], copied.reset(seed=5)[0])


def test_the_documented_arguments_and_observation_tables_are_their_declarations():
    """The argument table lists exactly the signature's arguments and the declared task
    conditions, and the observation table's rows are the declared fields, laid out as the
    env lays them out, with the bounds of its observation space."""
    import inspect
    import re

    from biped_slope_env.conditions import CONDITION_LIST
    from biped_slope_env.env import BipedSlopeEnv
    from biped_slope_env.observation import OBSERVATION_FIELDS

    doc = inspect.getdoc(BipedSlopeEnv)
    args = doc.split("## Arguments", 1)[1].split("##", 1)[0]
    documented = [n.strip() for row in re.findall(r"^\| ([\w, ]+) \|", args, re.M)[1:]
                  for n in row.split(",")]
    params = [p for p in inspect.signature(BipedSlopeEnv.__init__).parameters
              if p not in ("self", "conditions", "params")]
    assert sorted(documented) == sorted(params + [c.name for c in CONDITION_LIST])
    assert len(params) + 1 <= 15  # the signature, params included; the conditions by name
    rows = re.findall(r"^\| ([\d-]+) \| `(\w+)` \|", doc.split("## Observation space")[1]
                      .split("## Rewards")[0], re.M)
    assert [name for _, name in rows] == [name for name, _ in OBSERVATION_FIELDS]
    space = gym.make("BipedSlope-v0").observation_space
    for where, name in rows:
        lo, hi = observation_field(space.low, name), observation_field(space.high, name)
        first = int(where.split("-")[0])
        assert OBSERVATION_STRUCTURE[name][0] == first and lo.size == OBSERVATION_STRUCTURE[name][1]
        assert np.all(lo < hi)
