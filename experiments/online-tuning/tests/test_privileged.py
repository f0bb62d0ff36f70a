"""The asymmetric actor-critic (agents/privileged.py): the critic sees the truth, the actor not."""

import json

import numpy as np
import pytest
import torch as th
import yaml

import evaluate
import train
from agents.policies import load_policy
from agents.privileged import PRIVILEGED, PrivilegedObservation, truth
from biped_slope_env.env import BipedSlopeEnv

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def test_the_wrapper_appends_the_true_slope_payload_and_friction():
    env = PrivilegedObservation(BipedSlopeEnv(payload_kg=2.5, friction=0.7))
    obs, _ = env.reset(seed=0, options={"terrain": [(0.17, 7.18)]})
    n = env.env.observation_space.shape[0]
    assert env.observation_space.shape == (n + len(PRIVILEGED),)
    np.testing.assert_allclose(obs[n:], [0.0, 0.0, 0.5, 0.7], atol=1e-6)  # on the flat
    seen = []
    for _ in range(150):  # walk onto the slope: "ahead" sees it first, then the support foot
        obs, *_ = env.step(np.zeros(6, np.float32))
        seen.append(obs[n:n + 2].copy())
        np.testing.assert_allclose(obs[n:], truth(env), atol=0)
    seen = np.array(seen)
    first = [int(np.argmax(np.isclose(seen[:, i], 0.718, atol=1e-6))) for i in (0, 1)]
    assert np.isclose(seen[-1], 0.718, atol=1e-6).all() and 0 < first[1] < first[0]


@pytest.fixture(scope="module")
def critic_run(tmp_path_factory):
    raw = yaml.safe_load((ROOT / "agents" / "ppo.yml").read_text())
    hp = raw["BipedSlope-v0"]
    hp.update(n_envs=1, n_steps=64, batch_size=32, n_epochs=2, privileged_critic=True)
    hp["env_kwargs"] = {"slope_set": "train"}
    cfg = tmp_path_factory.mktemp("cfg") / "critic.yml"
    cfg.write_text(yaml.safe_dump(raw))
    out = tmp_path_factory.mktemp("runs") / "critic"
    assert train.main(["--timesteps", "128", "--n-envs", "1", "--seed", "0", "--out", str(out),
                       "--config", str(cfg), "--eval-freq", "64", "--eval-episodes", "1",
                       "--no-progress"]) == 0
    return out


def test_the_actor_ignores_the_truth_and_the_critic_reads_it(critic_run):
    policy = load_policy(str(critic_run))
    model = policy.model
    n_all = model.observation_space.shape[0]
    assert policy.n_pad == len(PRIVILEGED)
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(5, n_all)).astype(np.float32)
    other = obs.copy()
    other[:, -len(PRIVILEGED):] = rng.normal(size=(5, len(PRIVILEGED))) * 3
    with th.no_grad():
        a, _, _ = model.policy(th.as_tensor(obs), deterministic=True)
        b, _, _ = model.policy(th.as_tensor(other), deterministic=True)
        va = model.policy.predict_values(th.as_tensor(obs))
        vb = model.policy.predict_values(th.as_tensor(other))
    assert th.equal(a, b)  # bit for bit: the actor cannot depend on the truth
    assert not th.allclose(va, vb)  # the critic does
    # the benchmark gives the actor's observation only; the policy pads zeros for the critic
    actor_obs = obs[0, :n_all - len(PRIVILEGED)]
    act, _ = policy.predict(policy.normalize_obs(actor_obs), deterministic=True)
    assert act.shape == (6,)
    with_truth = np.concatenate([actor_obs, rng.normal(size=len(PRIVILEGED)) * 3])
    act_truth, _ = policy.predict(policy.normalize_obs(with_truth.astype(np.float32)),
                                  deterministic=True)
    np.testing.assert_array_equal(act, act_truth)  # zeros or the truth: the same action


def test_evaluate_runs_an_asymmetric_policy(critic_run, tmp_path):
    assert evaluate.main(["--policy", str(critic_run), "--slope-set", "paper", "--episodes",
                          "1", "--out", str(tmp_path / "res"), "--no-plots"]) == 0
    rows = json.loads((tmp_path / "res" / "results.json").read_text())
    assert len(rows) == 1 and rows[0]["episodes"] == 1 and rows[0]["policy"].startswith("ppo:")


@pytest.fixture(scope="module")
def teacher_and_parent(tmp_path_factory):
    """A tiny run without the truth, and a teacher started from it with a learning rate of
    zero (so that it stays exactly its warm start)."""
    raw = yaml.safe_load((ROOT / "agents" / "ppo.yml").read_text())
    hp = raw["BipedSlope-v0"]
    hp.update(n_envs=1, n_steps=64, batch_size=32, n_epochs=2)
    hp["env_kwargs"] = {"slope_set": "train"}
    cfgs = tmp_path_factory.mktemp("cfg")
    (cfgs / "plain.yml").write_text(yaml.safe_dump(raw))
    hp.update(privileged_actor=True, learning_rate=0.0)
    (cfgs / "teacher.yml").write_text(yaml.safe_dump(raw))
    runs = tmp_path_factory.mktemp("runs")
    common = ["--n-envs", "1", "--seed", "0", "--eval-freq", "64", "--eval-episodes", "1",
              "--no-progress"]
    assert train.main(["--timesteps", "128", "--out", str(runs / "plain"),
                       "--config", str(cfgs / "plain.yml"), *common]) == 0
    assert train.main(["--timesteps", "64", "--out", str(runs / "teacher"), "--init-from",
                       str(runs / "plain"), "--config", str(cfgs / "teacher.yml"), *common]) == 0
    return runs / "teacher", runs / "plain"


def test_a_teacher_starts_as_its_parent_and_reads_the_truth(teacher_and_parent):
    """The warm start widens the parent exactly (agents/teacher.py): the old inputs' weights
    are the parent's, the truth's are zero, so the teacher's action on an observation is the
    parent's whatever the truth says; its statistics are the parent's with mean 0 and variance
    1 appended."""
    import pickle

    from agents.ppo import make_vec_env
    from agents.teacher import widen_vecnormalize

    teacher_dir, parent_dir = teacher_and_parent
    teacher = load_policy(f"teacher:{teacher_dir}")
    parent = load_policy(str(parent_dir))
    n = parent.model.observation_space.shape[0]
    assert teacher.model.observation_space.shape == (n + len(PRIVILEGED),)
    assert teacher.env_wrapper is PrivilegedObservation and teacher.name.startswith("teacher:")
    tw, pw = teacher.model.policy.state_dict(), parent.model.policy.state_dict()
    for k in ("mlp_extractor.policy_net.0.weight", "mlp_extractor.value_net.0.weight"):
        assert th.equal(tw[k][:, :n], pw[k]) and not tw[k][:, n:].any()
    rng = np.random.default_rng(1)
    obs = rng.normal(size=(8, n)).astype(np.float32)
    truths = rng.normal(size=(8, len(PRIVILEGED))).astype(np.float32) * 3
    with th.no_grad():
        a, _, _ = parent.model.policy(th.as_tensor(obs), deterministic=True)
        b, _, _ = teacher.model.policy(th.as_tensor(np.hstack([obs, truths])), deterministic=True)
    np.testing.assert_allclose(a.numpy(), b.numpy(), atol=1e-6)

    venv = make_vec_env({"slope_set": "train"}, 1, seed=0, privileged=True)
    with open(parent_dir / "best_vecnormalize.pkl", "rb") as f:
        old = pickle.load(f).obs_rms
    vn = widen_vecnormalize(str(parent_dir / "best_vecnormalize.pkl"), venv)
    np.testing.assert_array_equal(vn.obs_rms.mean, np.r_[old.mean, np.zeros(len(PRIVILEGED))])
    np.testing.assert_array_equal(vn.obs_rms.var, np.r_[old.var, np.ones(len(PRIVILEGED))])
    assert vn.reset().shape == (1, n + len(PRIVILEGED))
    vn.close()


def test_a_teacher_walks_only_as_a_diagnostic(teacher_and_parent, tmp_path, capsys):
    """``teacher:RUN`` walks an episode with the truth appended; the benchmark refuses it
    (evaluate.py, and its run folder as a plain policy), and a plain run is no teacher."""
    from agents.policies import run_job
    from agents.sb3 import PolicyError
    from biped_slope_env.benchmark.suites import suite, with_course

    teacher_dir, parent_dir = teacher_and_parent
    spec = with_course(suite("paper", 1)[0], 2)
    record = run_job((f"teacher:{teacher_dir}", spec, False, False))
    assert record["steps"] >= 1
    with pytest.raises(PolicyError, match="never walks the benchmark"):
        load_policy(str(teacher_dir))
    with pytest.raises(PolicyError, match="not a teacher's run"):
        load_policy(f"teacher:{parent_dir}")
    capsys.readouterr()
    assert evaluate.main(["--policy", f"teacher:{teacher_dir}", "--slope-set", "paper",
                          "--episodes", "1", "--out", str(tmp_path / "res"), "--no-plots"]) == 2
    err = capsys.readouterr().err.strip()
    assert "never a contender" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "res").exists()


def test_truth_sensitivity_is_zero_for_a_teacher_that_ignores_the_truth(teacher_and_parent):
    """``agents.teacher.truth_sensitivity``, the check that a teacher bounds anything: exactly
    0 while the truth's weights are the warm start's zeros, positive once they are not."""
    from agents.teacher import FIRST_LAYERS, truth_sensitivity
    from biped_slope_env.benchmark.suites import suite, with_course

    teacher = load_policy(f"teacher:{teacher_and_parent[0]}")
    specs = [with_course(suite("paper", 1)[0], 4)]  # the slope comes into view at once
    blind = truth_sensitivity(teacher, specs)
    assert blind["with_news"] > 0 and blind["mean_abs"] == 0.0
    layer = dict(teacher.model.policy.named_parameters())[FIRST_LAYERS[0]]
    saved = layer.data.clone()
    try:
        with th.no_grad():
            layer[:, -len(PRIVILEGED):] = 1.0
        assert truth_sensitivity(teacher, specs)["mean_abs"] > 0.0
    finally:
        layer.data.copy_(saved)
