"""train.py, evaluate.py and the zoo config: short runs that prove the paths work end to end."""

import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest
import yaml

import evaluate
import train
from agents.policies import ConstantPolicy, PolicyError, SB3Policy, load_policy, policy_name
from agents.training.config import load_config
from agents.training.saving import restore_evaluations
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.simulation import run_episode
from biped_slope_env.terrain import Terrain

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def tiny_config(tmp_path_factory):
    """The shipped config with a tiny rollout, so a few hundred steps train in seconds."""
    raw = yaml.safe_load((ROOT / "agents" / "configs" / "ppo.yml").read_text())
    hp = raw["BipedSlope-v0"]
    hp.update(n_envs=1, n_steps=64, batch_size=32, n_epochs=2)
    hp["env_kwargs"] = {"slope_set": "train"}
    path = tmp_path_factory.mktemp("cfg") / "tiny.yml"
    path.write_text(yaml.safe_dump(raw))
    return path


@pytest.fixture(scope="module")
def tiny_run(tiny_config, tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "tiny"
    rc = train.main(["--timesteps", "192", "--n-envs", "1", "--seed", "0", "--out", str(out),
                     "--config", str(tiny_config), "--eval-freq", "128", "--eval-episodes", "1",
                     "--checkpoint-freq", "64", "--no-progress"])
    assert rc == 0
    return out


def test_shipped_config_parses():
    cfg = load_config(ROOT / "agents" / "configs" / "ppo.yml")
    assert cfg["hyperparams"]["policy_kwargs"]["log_std_init"] < -1  # starts near the baseline
    assert cfg["normalize"]["norm_obs"] is True


def test_env_wrapper_takes_arguments_in_the_zoos_form(tmp_path):
    """``{module.Class: {arg: value}}`` (rl-zoo's form) reaches the wrapper: a config can
    oversample the change courses; a misspelt argument is a one-line error at load time."""
    from agents.training.envs import wrap_env
    from biped_slope_env.env import BipedSlopeEnv

    name = "biped_slope_env.benchmark.suite_env.StratifiedTrainEnv"
    raw = {"base": str(ROOT / "agents" / "configs" / "ppo_residual.yml"),
           "BipedSlope-v0": {"env_wrapper": {name: {"change_fraction": 1.0}}}}
    path = tmp_path / "c.yml"
    path.write_text(yaml.safe_dump(raw))
    cfg = load_config(path)
    env = wrap_env(BipedSlopeEnv(**cfg["env_kwargs"]), env_wrapper=cfg["env_wrapper"])
    cells = {env.reset(seed=seed)[1]["episode_cell"] for seed in range(4)}
    assert cells == {"change"}  # the default draws one in eight
    raw["BipedSlope-v0"]["env_wrapper"] = {name: {"change_fractoin": 1.0}}
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(ValueError, match="change_fractoin"):
        load_config(path)


def test_a_few_hundred_ppo_steps_save_a_model_that_evaluate_loads(tiny_run, tmp_path):
    for name in ("model.zip", "vecnormalize.pkl", "best_model.zip", "best_vecnormalize.pkl",
                 "config.yml", "summary.json"):
        assert (tiny_run / name).exists(), name
    assert json.loads((tiny_run / "summary.json").read_text())["timesteps"] >= 192
    assert list((tiny_run / "checkpoints").glob("model_*_steps.zip"))
    out = tmp_path / "res"
    rc = evaluate.main(["--policy", str(tiny_run), "--policy", "baseline", "--slope-set",
                        "paper", "--episodes", "1", "--out", str(out), "--no-plots"])
    assert rc == 0
    rows = json.loads((out / "results.json").read_text())
    assert [r["policy"] for r in rows] == [policy_name(str(tiny_run)), "baseline"]


def test_baseline_through_evaluate_is_the_standalone_controller(tmp_path):
    rc = evaluate.main(["--policy", "baseline", "--slope-set", "paper", "--exact", "--out",
                        str(tmp_path), "--no-plots"])
    assert rc == 0
    rows = json.loads((tmp_path / "results.json").read_text())
    # the documented schema
    for key in ("policy", "slope_set", "episodes", "success_rate", "success_ci95", "distance_m",
                "distance_m_ci95", "slope_error_deg", "cog_rms_m", "torso_rms_deg", "energy_j"):
        assert key in rows[0], key
    assert len(rows[0]["success_ci95"]) == 2 and rows[0]["episodes"] == 1
    rec = rows[0]["records"][0]
    _, log = run_episode(DEFAULT_PARAMS, Terrain([(0.22, 7.18)]), steps=10)
    assert rec["estimates_deg"] == [t.estimate_deg for t in log.truth]
    assert rec["success"] and rows[0]["success_rate"] == 1.0
    assert (tmp_path / "results.csv").read_text().startswith("policy,slope_set,episodes")


def test_constant_policy_file_and_bad_files(tmp_path):
    good = tmp_path / "c.json"
    good.write_text(json.dumps({"action": [0, 0, 0, 0.5, 0.5, 0]}))
    assert ConstantPolicy.load(good).action[3] == pytest.approx(0.5)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert evaluate.main(["--policy", f"constant:{bad}", "--out", str(tmp_path)]) == 2
    zipless = tmp_path / "model.zip"
    zipless.write_bytes(b"garbage")
    with pytest.raises(PolicyError, match="corrupted"):
        SB3Policy(str(zipless))
    with pytest.raises(PolicyError, match="no such"):
        SB3Policy(str(tmp_path / "missing.zip"))


@pytest.mark.slow
def test_rl_zoo_starts_training_from_our_yaml(tiny_config, tmp_path):
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "BipedSlope-v0",
           "--gym-packages", "biped_slope_env", "--conf-file", str(tiny_config), "-n", "64",
           "--log-folder", str(tmp_path), "--eval-freq", "-1", "--seed", "0"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    assert list(tmp_path.rglob("BipedSlope-v0.zip"))


def test_residual_around_a_constant_is_saved_and_applied(tiny_config, tmp_path):
    const = tmp_path / "c.json"
    const.write_text(json.dumps({"action": [0.5, -0.5, 0, 0, 0.25, 0]}))
    out = tmp_path / "run"
    assert train.main(["--timesteps", "64", "--n-envs", "1", "--out", str(out), "--config",
                       str(tiny_config), "--action-offset", str(const), "--eval-freq", "64",
                       "--eval-episodes", "1", "--no-progress"]) == 0
    policy = SB3Policy(str(out))
    assert policy.offset.tolist() == [0.5, -0.5, 0, 0, 0.25, 0]
    import numpy as np

    a, _ = policy.predict(np.zeros(35, np.float32))
    # a fresh policy's mean is near zero, so its action is near the constant
    assert np.max(np.abs(a - policy.offset)) < 0.1


def test_a_residual_cost_charges_each_decision_for_leaving_the_constant(tmp_path, monkeypatch):
    """``ResidualCost`` (the shipped recipe's ``learning_wrapper``) lowers each decision's
    reward by cost × mean(a²) of the policy's residual, and nothing else: the gains applied and
    the observation are the residual run's; the zero residual is free; train.py gives it to
    both its training and its evaluation envs; a bad value is a one-line error at load time."""
    import numpy as np

    from agents.training import envs

    cfg = load_config(ROOT / "agents" / "configs" / "ppo_residual.yml")
    (name, kwargs), = cfg["learning_wrapper"]
    assert name == "agents.training.envs.ResidualCost" and kwargs["cost"] > 0
    cost = kwargs["cost"]
    env_kwargs = {"decision": "step", "course_steps": 3}
    offset = tmp_path / "c.json"
    offset.write_text(json.dumps({"action": [0.5, -0.5, 0.0, 0.0, 0.25, 0.0]}))
    plain = envs.make_vec_env(env_kwargs, 1, seed=3, base_path=offset)
    charged = envs.make_vec_env(env_kwargs, 1, seed=3, base_path=offset,
                                learning_wrapper=cfg["learning_wrapper"])
    assert np.array_equal(plain.reset(), charged.reset())
    for a in ([0.0] * 6, [0.5, -0.5, 0.0, 0.2, 1.5, -0.1]):  # 1.5 counts as 1 (clipped)
        act = np.asarray([a], np.float32)
        o1, r1, _, i1 = plain.step(act)
        o2, r2, _, i2 = charged.step(act)
        want = cost * float(np.mean(np.clip(a, -1, 1) ** 2))
        assert r1[0] - r2[0] == pytest.approx(want, abs=1e-5)
        assert i2[0]["residual_cost"] == pytest.approx(want) and "residual_cost" not in i1[0]
        assert np.array_equal(o1, o2) and i1[0]["gains"] == i2[0]["gains"]
    assert want > 0

    seen = []
    real = envs.make_vec_env

    def spy(*args, **kw):
        seen.append(kw.get("learning_wrapper"))
        if len(seen) == 2:
            raise KeyboardInterrupt  # both envs made: stop before any training
        return real(*args, **kw)

    monkeypatch.setattr(envs, "make_vec_env", spy)
    assert train.main(["--config", str(ROOT / "agents" / "configs" / "ppo_residual.yml"),
                       "--out", str(tmp_path / "r"), "--timesteps", "64",
                       "--no-progress"]) == 130
    assert seen == [cfg["learning_wrapper"]] * 2  # the training env, then the evaluation env
    for bad in (-1.0, "much"):
        (tmp_path / "bad.yml").write_text(yaml.safe_dump({
            "base": str(ROOT / "agents" / "configs" / "ppo_residual.yml"),
            "BipedSlope-v0": {"learning_wrapper": {name: {"cost": bad}}}}))
        cfg_bad = load_config(tmp_path / "bad.yml")
        with pytest.raises(ValueError, match="cost must be a number >= 0"):
            envs.ResidualCost(None, **cfg_bad["learning_wrapper"][0][1])


def test_perturbed_episodes_are_independent_draws_and_exact_ones_are_not():
    from biped_slope_env.benchmark import PERTURBATION, suite

    exact = suite("mixed", 8, seed=0, perturb=False)
    pert = suite("mixed", 8, seed=0)
    # exact: episodes 0 and 4 are the same terrain and conditions (a repeat, not a sample)
    assert exact[0].terrain == exact[4].terrain and exact[0].conditions == exact[4].conditions
    # perturbed: every episode differs, stays near its named terrain, and is reproducible
    assert len({(p.terrain, p.conditions["friction"]) for p in pert}) == 8
    for e, p in zip(exact, pert, strict=True):
        assert e.seed == p.seed and e.label == p.label
        for (x0, a0), (x1, a1) in zip(e.terrain.segments, p.terrain.segments, strict=True):
            assert abs(x1 - x0) <= PERTURBATION["start_jitter_m"] + 1e-9
            assert abs(a1 - a0) <= PERTURBATION["angle_jitter_deg"] + 1e-9
            assert (a0 == 0.0) == (a1 == 0.0)
        lo, hi = PERTURBATION["friction"]
        assert lo <= p.conditions["friction"] <= hi
    assert suite("mixed", 8, seed=0) == pert
    # the hard suite keeps its own conditions under the nuisances
    hard = suite("hard", 5, seed=0)
    assert hard[0].conditions["step_period_s"] == 1.0 and "friction" in hard[0].conditions


def _train_briefly(config: pathlib.Path, out: pathlib.Path, steps: int) -> pathlib.Path:
    """``steps`` decisions of train.py on one env, evaluated once at the end."""
    assert train.main(["--timesteps", str(steps), "--n-envs", "1", "--out", str(out),
                       "--config", str(config), "--eval-freq", str(steps),
                       "--eval-episodes", "1", "--no-progress"]) == 0
    return out


def test_evaluate_gives_a_model_the_observation_it_was_trained_with(tiny_config, tmp_path,
                                                                    capsys):
    """A run folder and each of its checkpoints load with the run's observation settings and
    their own statistics; two policies of one name are refused before anything is walked."""
    raw = yaml.safe_load(tiny_config.read_text())
    raw["BipedSlope-v0"]["env_kwargs"]["controller_obs"] = True
    raw["BipedSlope-v0"]["checkpoint_freq"] = 32
    cfg = tmp_path / "obs.yml"
    cfg.write_text(yaml.safe_dump(raw))
    out = _train_briefly(cfg, tmp_path / "run", 64)
    policy = load_policy(str(out))
    assert policy.env_kwargs == {"controller_obs": True}
    assert policy.model.observation_space.shape == (42,)
    checkpoint = load_policy(str(out / "checkpoints" / "model_32_steps.zip"))
    assert checkpoint.env_kwargs == {"controller_obs": True}
    assert checkpoint.name == "ppo:run/model_32_steps"
    assert policy.vecnormalize is not None  # ppo.yml normalizes observations
    assert checkpoint.vecnormalize is not None  # and the checkpoint has its own statistics
    assert evaluate.main(["--policy", str(out), "--slope-set", "paper", "--exact", "--out",
                          str(tmp_path / "res"), "--no-plots"]) == 0
    capsys.readouterr()
    twin = tmp_path / "elsewhere" / "run"
    twin.parent.mkdir()
    twin.symlink_to(out, target_is_directory=True)
    assert evaluate.main(["--policy", str(out), "--policy", str(twin), "--out",
                          str(tmp_path / "res2"), "--no-plots"]) == 2
    assert "are both named ppo:run/best_model" in capsys.readouterr().err
    assert not (tmp_path / "res2").exists()


def test_a_run_on_a_schedule_base_walks_with_that_base(tmp_path):
    """A residual on the contextual schedule (three inputs, one of them the load estimate)
    keeps the whole schedule beside its model, so evaluate.py adds the same base gains that
    training added."""
    raw = {"base": str(ROOT / "agents" / "configs" / "ppo_context.yml"), "BipedSlope-v0": {
        "n_steps": 32, "batch_size": 16, "n_epochs": 1}}
    cfg = tmp_path / "context.yml"
    cfg.write_text(yaml.safe_dump(raw))
    out = _train_briefly(cfg, tmp_path / "run", 32)
    policy = load_policy(str(out))
    source = load_policy(f"schedule:{ROOT / 'models' / 'contenders' / 'context.json'}")
    assert policy.base.inputs == source.inputs == ["step_period_s", "load_estimate_kg",
                                                   "slope_estimate_deg"]
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs = rng.uniform(0.0, 1.0, size=policy.model.observation_space.shape).astype(np.float32)
        assert np.array_equal(policy.base.predict(obs)[0], source.predict(obs)[0])


@pytest.mark.slow
def test_a_recurrent_policy_keeps_its_memory_through_an_episode(tmp_path):
    """``policy: MlpLstmPolicy`` trains sb3-contrib's RecurrentPPO; evaluate.py loads it as
    such, and the benchmark's episode loop hands each decision the LSTM state the previous one
    left (an episode start only at the first), so a policy's memory is not silently void."""
    from sb3_contrib import RecurrentPPO

    from biped_slope_env.benchmark import run_policy_episode
    from biped_slope_env.benchmark.stratified import stratified_suite

    raw = {"base": str(ROOT / "agents" / "configs" / "ppo_residual.yml"), "BipedSlope-v0": {
        "policy": "MlpLstmPolicy", "n_steps": 32, "batch_size": 16, "n_epochs": 2,
        "policy_kwargs": "dict(lstm_hidden_size=16, net_arch=dict(pi=[16], vf=[16]))"}}
    cfg = tmp_path / "lstm.yml"
    cfg.write_text(yaml.safe_dump(raw))
    out = _train_briefly(cfg, tmp_path / "run", 32)
    policy = load_policy(str(out))
    assert isinstance(policy.model, RecurrentPPO)

    calls = []

    class Spy:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            action, new = policy.predict(obs, state, episode_start, deterministic)
            calls.append((state, bool(episode_start[0]), new))
            return action, new

    run_policy_episode(Spy(), stratified_suite("val")[0], env_kwargs=policy.env_kwargs)
    assert len(calls) > 3
    assert calls[0][0] is None and calls[0][1]
    for (_, _, left), (given, start, _) in zip(calls[:-1], calls[1:], strict=True):
        assert given is left and not start


def test_paired_comparison_counts_discordant_episodes():
    from agents.harness.stats import paired_success

    a = [{"seed": i, "success": s} for i, s in enumerate([1, 1, 1, 1, 1, 1, 1, 0])]
    b = [{"seed": i, "success": s} for i, s in enumerate([0, 0, 0, 0, 0, 0, 1, 1])]
    c = paired_success(a, b)
    assert (c["wins"], c["losses"]) == (6, 1)
    assert abs(c["p_value"] - 16 / 128) < 1e-12  # 2 * P(X <= 1), X ~ Bin(7, 1/2)
    with pytest.raises(ValueError, match="same episodes"):
        paired_success(a, b[::-1])


@pytest.mark.slow
def test_resume_keeps_the_earlier_evaluations_and_best_score(tiny_config, tmp_path):
    import types

    import numpy as np

    out = tmp_path / "run"
    common = ["--n-envs", "1", "--seed", "0", "--out", str(out), "--config", str(tiny_config),
              "--eval-freq", "64", "--eval-episodes", "1", "--no-progress"]
    assert train.main(["--timesteps", "128", *common]) == 0
    with np.load(out / "evaluations.npz") as d:
        before = d["timesteps"].tolist(), d["results"].tolist()
    assert train.main(["--timesteps", "256", "--resume", *common]) == 0
    with np.load(out / "evaluations.npz") as d:
        after = d["timesteps"].tolist(), d["results"].tolist()
    assert len(after[0]) > len(before[0])
    assert after[0][:len(before[0])] == before[0] and after[1][:len(before[1])] == before[1]
    resumed = types.SimpleNamespace()  # what a resumed EvalCallback starts from
    restore_evaluations(resumed, out / "evaluations.npz")
    assert resumed.best_mean_reward == max(np.mean(r) for r in after[1])
    cfg = yaml.safe_load((out / "config.yml").read_text())
    assert "--resume" in cfg["command"] and len(cfg["earlier_commands"]) == 1


@pytest.mark.slow
def test_an_off_policy_run_resumes_with_its_replay_buffer_and_walks_under_its_name(tmp_path):
    """SAC (sac_residual.yml's learner) stopped and resumed: the replay buffer comes back with
    every decision of the first part, the run continues to the total, evaluations fall at
    multiples of the frequency on both sides of the resume, and evaluate.py names its models
    as SAC's, so that goals and tables do not take it for a PPO run."""
    from stable_baselines3 import SAC

    raw = {"base": str(ROOT / "agents" / "configs" / "sac_residual.yml"), "BipedSlope-v0": {
        "batch_size": 16, "learning_starts": 16, "policy_kwargs": "dict(net_arch=[16, 16])"}}
    cfg = tmp_path / "sac.yml"
    cfg.write_text(yaml.safe_dump(raw))
    out = tmp_path / "run"
    common = ["--n-envs", "1", "--seed", "0", "--out", str(out), "--config", str(cfg),
              "--eval-freq", "16", "--eval-episodes", "1", "--no-progress"]
    assert train.main(["--timesteps", "24", *common]) == 0
    assert train.main(["--timesteps", "40", "--resume", *common]) == 0
    with np.load(out / "evaluations.npz") as d:
        assert d["timesteps"].tolist() == [16, 32]
    model = SAC.load(out / "model.zip", device="cpu")
    model.load_replay_buffer(out / "model_replay_buffer.pkl")
    assert model.num_timesteps == 40 and model.replay_buffer.size() == 40
    assert load_policy(str(out)).name == "sac:run/best_model"


def test_a_warm_start_begins_from_the_earlier_runs_weights_with_its_own_config(
        tiny_run, tiny_config, tmp_path, capsys):
    """``--init-from``: the new run's policy is the earlier run's best model (with a learning
    rate of zero it stays exactly that, where a fresh model of the same seed does not), its
    steps count from zero, and a model of another shape, another offset or statistics of
    another observation is a one-line error."""
    import torch

    raw = yaml.safe_load(tiny_config.read_text())
    raw["BipedSlope-v0"]["learning_rate"] = 0.0
    frozen = tmp_path / "frozen.yml"
    frozen.write_text(yaml.safe_dump(raw))
    common = ["--timesteps", "64", "--n-envs", "1", "--seed", "3", "--config", str(frozen),
              "--eval-freq", "64", "--eval-episodes", "1", "--no-progress"]
    assert train.main([*common, "--out", str(tmp_path / "warm"), "--init-from",
                       str(tiny_run)]) == 0
    assert train.main([*common, "--out", str(tmp_path / "fresh")]) == 0

    def weights(folder):
        return load_policy(str(folder)).model.policy.state_dict()

    source = weights(tiny_run / "best_model.zip")
    assert all(torch.equal(v, weights(tmp_path / "warm" / "model.zip")[k])
               for k, v in source.items())
    assert not all(torch.equal(v, weights(tmp_path / "fresh" / "model.zip")[k])
                   for k, v in source.items())
    assert json.loads((tmp_path / "warm" / "summary.json").read_text())["timesteps"] == 64

    def observations_counted(path):  # VecNormalize's running count of observations
        import pickle

        with open(path, "rb") as f:
            return pickle.load(f).obs_rms.count

    # the statistics go on from the earlier run's: its count plus what this run saw
    fresh = observations_counted(tmp_path / "fresh" / "vecnormalize.pkl")
    assert observations_counted(tmp_path / "warm" / "vecnormalize.pkl") == pytest.approx(
        observations_counted(tiny_run / "best_vecnormalize.pkl") + fresh - 1e-4)

    const = tmp_path / "c.json"
    const.write_text(json.dumps({"action": [0.5, -0.5, 0, 0, 0.25, 0]}))
    assert train.main([*common, "--out", str(tmp_path / "off"), "--init-from", str(tiny_run),
                       "--action-offset", str(const)]) == 2
    raw["BipedSlope-v0"]["policy_kwargs"] = "dict(net_arch=[16])"
    other = tmp_path / "other.yml"
    other.write_text(yaml.safe_dump(raw))
    assert train.main([*common, "--config", str(other), "--out", str(tmp_path / "shape"),
                       "--init-from", str(tiny_run)]) == 2
    assert not (tmp_path / "shape").exists() and not (tmp_path / "off").exists()
    raw["BipedSlope-v0"].pop("policy_kwargs")  # another observation, 42 numbers, not 35
    raw["BipedSlope-v0"]["env_kwargs"] = {"slope_set": "train", "controller_obs": True}
    other.write_text(yaml.safe_dump(raw))
    capsys.readouterr()
    assert train.main([*common, "--config", str(other), "--out", str(tmp_path / "obs"),
                       "--init-from", str(tiny_run)]) == 2
    err = capsys.readouterr().err.strip()
    assert "observation statistics are for observations of shape (35,)" in err
    assert len(err.splitlines()) == 1 and not (tmp_path / "obs").exists()


def test_model_selection_takes_success_before_return(monkeypatch):
    """Of two evaluations that disagree, the one with more successes is kept, even with the
    lower return; a later one with a higher return but fewer successes is not."""
    from types import SimpleNamespace

    import gymnasium as gym
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.logger import configure

    from agents.training.callbacks import success_first_eval_callback

    # (returns, successes) of three evaluations in turn: the second succeeds more with less
    # return, the third has the best return of all but fewer successes than the second
    scripted = iter([([50.0, 50.0], [1.0, 0.0]), ([10.0, 10.0], [1.0, 1.0]),
                     ([90.0, 90.0], [0.0, 1.0])])

    def fake_evaluation(self):
        r, s = next(scripted)
        self.evaluations_results.append(r)
        self.evaluations_successes.append(s)
        return True

    monkeypatch.setattr(EvalCallback, "_on_step", fake_evaluation)
    kept = []
    cb = success_first_eval_callback(gym.make("CartPole-v1"), n_eval_episodes=2, eval_freq=1,
                                     log_path=None,
                                     on_new_best=lambda: kept.append(len(cb.evaluations_results)))
    cb.model = SimpleNamespace(logger=configure(None, []))
    for _ in range(3):
        cb.n_calls += 1
        cb._on_step()
    assert kept == [1, 2]  # the first, then the all-success one; never the high-return third
    assert cb.best_key == (1.0, 10.0)


def test_a_run_without_a_selection_says_so_and_evaluate_names_the_file_it_walks(
        tiny_config, tmp_path, capsys):
    out = tmp_path / "short"
    assert train.main(["--timesteps", "64", "--n-envs", "1", "--seed", "0", "--out", str(out),
                       "--config", str(tiny_config), "--eval-freq", "1000",
                       "--checkpoint-freq", "1000", "--no-progress"]) == 0
    said = capsys.readouterr().out
    assert not (out / "best_model.zip").exists()
    assert "no best model yet: no selection has run in 64 steps (one runs every 1,000)" in said
    assert evaluate.main(["--policy", str(out), "--slope-set", "paper", "--episodes", "1",
                          "--steps", "1", "--out", str(tmp_path / "res"), "--no-plots"]) == 0
    assert (f"--policy {out} walks {out / 'model.zip'} (its last save: the run has no "
            "best_model.zip") in capsys.readouterr().err
