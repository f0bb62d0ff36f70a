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
