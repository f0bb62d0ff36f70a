"""PPO set-up from one documented config (``agents/ppo.yml``, rl-baselines3-zoo's format).

- ``load_config``: the hyperparameters, ``policy_kwargs`` and ``normalize`` parsed as the zoo
  does, and ``env_kwargs`` (the training distribution);
- ``make_vec_env``: ``SubprocVecEnv`` (started with ``workers.START_METHOD``, never ``fork``; or
  ``DummyVecEnv`` for one env) with ``Monitor``, wrapped in ``VecNormalize``;
- ``make_model``: PPO that starts at the baseline (action mean near zero, small std); with
  ``policy: MlpLstmPolicy`` sb3-contrib's ``RecurrentPPO`` (rl-zoo's ``ppo_lstm``), the
  issue-15 memory lever (``algo_class``);
- ``latest_save``, ``restore_evaluations``: what ``train.py --resume`` continues from;
- atomic saves of models, statistics and checkpoints.
"""

from __future__ import annotations

import copy
import json
import math
import pathlib
import re
import time

import numpy as np
import yaml

from biped_slope_env.fileio import atomic_path
from biped_slope_env.workers import START_METHOD

ENV_ID = "BipedSlope-v0"
QUALIFIED_ID = "biped_slope_env:BipedSlope-v0"  # imports the package in worker processes
DEFAULT_CONFIG = pathlib.Path(__file__).with_name("ppo.yml")
_ZOO_ONLY = ("n_envs", "n_timesteps", "normalize", "env_kwargs", "policy", "env_wrapper",
             "privileged_critic", "privileged_actor", "residual_cost", "anchor_cost")


def _eval_dict(text: str, key: str) -> dict:
    try:
        value = eval(text, {"__builtins__": {}}, {"dict": dict})  # the zoo's own convention
    except Exception as e:  # noqa: BLE001
        raise ValueError(f"{key}: cannot parse {text!r}: {e}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{key} must be a dict(...) expression, got {text!r}")
    return value


def _wrapper(spec, path) -> list | None:
    """rl-zoo's ``env_wrapper``, as a list of ``[module.Class, kwargs]``, each checked to import
    and to take its arguments. The zoo's three forms: one class path; a one-key mapping
    ``{module.Class: {arg: value}}``; or a list of either (applied in order, innermost first)."""
    if spec is None:
        return None
    import importlib
    import inspect

    out = []
    for item in spec if isinstance(spec, list) else [spec]:
        if isinstance(item, dict) and len(item) == 1:
            (name, kwargs), = item.items()
            kwargs = {} if kwargs is None else kwargs
        else:
            name, kwargs = item, {}
        if not isinstance(name, str) or "." not in name or not isinstance(kwargs, dict):
            raise ValueError(f"{path}: env_wrapper must be 'module.Class', "
                             f"{{'module.Class': {{arg: value}}}} or a list of these, "
                             f"got {item!r}")
        module, _, cls = name.rpartition(".")
        try:
            wrapper = getattr(importlib.import_module(module), cls)
        except (ImportError, AttributeError):
            raise ValueError(f"{path}: env_wrapper {name!r} does not import") from None
        try:
            inspect.signature(wrapper).bind(None, **kwargs)
        except TypeError as e:
            raise ValueError(f"{path}: env_wrapper {name!r}: {e}") from None
        out.append([name, dict(kwargs)])
    return out


def _cost(value, path, key: str) -> float:
    try:
        cost = float(value)
    except (TypeError, ValueError):
        cost = float("nan")
    if not (math.isfinite(cost) and cost >= 0):
        raise ValueError(f"{path}: {key} must be a number >= 0, got {value!r}")
    return cost


def load_config(path: str | pathlib.Path = DEFAULT_CONFIG, env_id: str = ENV_ID) -> dict:
    """The config as a dict: ``hyperparams`` (for PPO), ``env_kwargs``, ``n_envs``,
    ``n_timesteps``, ``normalize`` (VecNormalize kwargs or None), ``policy``."""
    path = pathlib.Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such config file") from None
    except yaml.YAMLError as e:
        raise ValueError(f"{path}: not valid YAML: {e}") from None
    if not isinstance(raw, dict) or env_id not in raw:
        raise ValueError(f"{path}: expected a top-level key {env_id!r} (rl-zoo format)")
    hp = copy.deepcopy(raw[env_id])
    cfg = {
        "n_envs": int(hp.get("n_envs", 1)),
        "n_timesteps": int(float(hp.get("n_timesteps", 1e5))),
        "policy": hp.get("policy", "MlpPolicy"),
        "env_kwargs": dict(hp.get("env_kwargs") or {}),
        "normalize": None,
        "env_wrapper": _wrapper(hp.get("env_wrapper"), path),
        # the critic sees the true conditions, the actor does not (agents/privileged.py)
        "privileged_critic": bool(hp.get("privileged_critic", False)),
        # the actor sees them too: a teacher, a diagnostic that never walks the benchmark
        # (agents/teacher.py)
        "privileged_actor": bool(hp.get("privileged_actor", False)),
        # a cost per decision on the policy's residual, cost × mean(a²) (offset_wrapper_class)
        "residual_cost": _cost(hp.get("residual_cost", 0.0), path, "residual_cost"),
        # a cost per decision on leaving the warm start's policy (agents/anchor.py; needs
        # train.py --init-from, the run it anchors to)
        "anchor_cost": _cost(hp.get("anchor_cost", 0.0), path, "anchor_cost"),
    }
    if cfg["privileged_critic"] and cfg["privileged_actor"]:
        raise ValueError(f"{path}: privileged_critic and privileged_actor: pass one (a teacher's "
                         "actor and critic both see the truth)")
    norm = hp.get("normalize", False)
    if isinstance(norm, str):
        cfg["normalize"] = _eval_dict(norm, "normalize")
    elif norm:
        cfg["normalize"] = {}
    if cfg["normalize"] is not None:
        cfg["normalize"].setdefault("gamma", hp.get("gamma", 0.99))
    hyper = {k: v for k, v in hp.items() if k not in _ZOO_ONLY}
    if isinstance(hyper.get("policy_kwargs"), str):
        hyper["policy_kwargs"] = _eval_dict(hyper["policy_kwargs"], "policy_kwargs")
    for k in ("learning_rate", "clip_range", "gamma", "gae_lambda", "ent_coef", "vf_coef"):
        if k in hyper:
            hyper[k] = float(hyper[k])
    _check_hyperparams(path, hyper, cfg["policy"])
    cfg["hyperparams"] = hyper
    cfg["env_kwargs"] = {k: tuple(v) if isinstance(v, list) else v
                         for k, v in cfg["env_kwargs"].items()}
    return cfg


RECURRENT_POLICIES = ("MlpLstmPolicy",)  # policies that need sb3-contrib's RecurrentPPO


def algo_class(policy: str):
    """PPO, or sb3-contrib's RecurrentPPO for an LSTM policy (memory across decisions)."""
    if policy in RECURRENT_POLICIES:
        from sb3_contrib import RecurrentPPO

        return RecurrentPPO
    from stable_baselines3 import PPO

    return PPO


def _check_hyperparams(path: pathlib.Path, hyper: dict, policy: str = "MlpPolicy") -> None:
    """Unknown PPO arguments are a one-line error now, not a TypeError after start-up."""
    import inspect

    known = set(inspect.signature(algo_class(policy).__init__).parameters) - {
        "self", "policy", "env"}
    unknown = sorted(set(hyper) - known)
    if unknown:
        raise ValueError(f"{path}: unknown PPO hyperparameter(s) {', '.join(unknown)}")


def rollout_steps(cfg: dict, n_envs: int) -> int:
    """Env steps PPO collects per update (n_steps x n_envs): it trains in whole rollouts."""
    import inspect

    from stable_baselines3 import PPO

    default = inspect.signature(PPO.__init__).parameters["n_steps"].default
    return int(cfg["hyperparams"].get("n_steps", default)) * n_envs


def make_vec_env(env_kwargs: dict, n_envs: int, seed: int, normalize: dict | None = None,
                 training: bool = True, action_offset=None, suite=None, env_wrapper=None,
                 privileged: bool = False, residual_cost: float = 0.0,
                 anchor: tuple[str, float] | None = None):
    """Vectorized, monitored (and normalized) BipedSlope-v0 envs, each seeded ``seed + i``;
    with ``action_offset``, the policy acts as a residual around that fixed action; with
    ``suite`` (a list of ``EpisodeSpec``), every env replays those episodes in order
    (``benchmark.suite_env.SuiteEnv``), whatever the seed; ``env_wrapper`` (a config's rl-zoo
    key, as ``load_config`` lists it: ``[module.Class, kwargs]`` pairs) wraps each env first;
    ``privileged`` appends the true conditions for an asymmetric critic (``agents.privileged``);
    ``residual_cost`` charges each decision ``residual_cost × mean(a²)`` for the policy's action
    ``a`` (its residual around the offset, or around the hand-tuned gains without one);
    ``anchor`` = ``(run folder, cost)`` charges each decision ``cost × mean((a − a_parent)²)``
    for leaving that run's policy (``agents.anchor.ParentAnchor``).
    """
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    cls = SubprocVecEnv if n_envs > 1 else DummyVecEnv
    wrap = {}
    if residual_cost and action_offset is None:
        action_offset = [0.0] * 6  # the residual is then the action itself
    if (action_offset is not None or suite is not None or env_wrapper is not None or privileged
            or anchor is not None):
        wrap = {"wrapper_class": _wrap_env,
                "wrapper_kwargs": {"offset": None if action_offset is None else
                                   list(action_offset), "suite": suite,
                                   "env_wrapper": env_wrapper, "privileged": privileged,
                                   "residual_cost": residual_cost,
                                   "anchor": None if anchor is None else
                                   (str(anchor[0]), float(anchor[1]))}}
    # never fork a parent that runs torch's threads (biped_slope_env.workers)
    vec_kwargs = {"start_method": START_METHOD} if n_envs > 1 else None
    venv = sb3_make_vec_env(QUALIFIED_ID, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs,
                            vec_env_cls=cls, vec_env_kwargs=vec_kwargs, **wrap)
    if normalize is not None:
        venv = VecNormalize(venv, training=training, **normalize)
        if not training:
            venv.norm_reward = False
    return venv


def make_model(cfg: dict, venv, seed: int, tensorboard_log: str | None = None):
    policy = cfg["policy"]
    algo = algo_class(policy)
    for key in ("privileged_critic", "privileged_actor"):
        if cfg.get(key) and policy != "MlpPolicy":
            raise ValueError(f"{key} needs policy 'MlpPolicy', not {policy!r}")
    if cfg.get("privileged_critic"):
        from agents.privileged import AsymmetricActorCriticPolicy

        policy = AsymmetricActorCriticPolicy
    return algo(policy, venv, seed=seed, tensorboard_log=tensorboard_log, verbose=0,
                device="cpu", **cfg["hyperparams"])


def atomic_save_model(model, path: str | pathlib.Path) -> None:
    """``model.save`` through a temporary file and a rename: a crash never leaves half a zip."""
    with atomic_path(path, suffix=".zip") as tmp:
        model.save(str(tmp))


def atomic_save_vecnormalize(vecnormalize, path: str | pathlib.Path) -> None:
    with atomic_path(path) as tmp:
        vecnormalize.save(str(tmp))


def atomic_checkpoint_callback(*args, **kwargs):
    """SB3's CheckpointCallback, writing each checkpoint atomically."""
    from stable_baselines3.common.callbacks import CheckpointCallback

    class AtomicCheckpointCallback(CheckpointCallback):
        def _on_step(self) -> bool:
            if self.n_calls % self.save_freq == 0:
                atomic_save_model(self.model, self._checkpoint_path(extension="zip"))
                vn = self.model.get_vec_normalize_env()
                if self.save_vecnormalize and vn is not None:
                    atomic_save_vecnormalize(
                        vn, self._checkpoint_path("vecnormalize_", extension="pkl"))
            return True

    return AtomicCheckpointCallback(*args, **kwargs)


def _wrap_env(env, offset=None, suite=None, env_wrapper=None, privileged=False,
              residual_cost=0.0, anchor=None):
    """The config's wrapper, the suite replay (they own the resets), the true conditions for
    an asymmetric critic, the action offset (and the cost on the residual around it), the cost
    on leaving a parent policy (outermost: it sees the policy's own action)."""
    if env_wrapper is not None:
        import importlib

        for name, kwargs in env_wrapper:  # load_config's [module.Class, kwargs] pairs
            module, _, cls = name.rpartition(".")
            env = getattr(importlib.import_module(module), cls)(env, **kwargs)
    if suite is not None:
        from biped_slope_env.benchmark.suite_env import SuiteEnv

        env = SuiteEnv(env, suite)
    if privileged:
        from agents.privileged import PrivilegedObservation

        env = PrivilegedObservation(env)
    if offset is not None:
        env = offset_wrapper_class()(env, offset, residual_cost)
    if anchor is not None:
        from agents.anchor import ParentAnchor

        env = ParentAnchor(env, anchor[0], anchor[1], offset)
    return env


def offset_wrapper_class():
    """A Gymnasium ActionWrapper: the policy's action is a residual around a fixed action c,
    ``a_env = clip(c + a, -1, 1)`` (e.g. the best constant gains, agents/constant.py). With a
    ``cost`` > 0, each decision's reward is lowered by ``cost × mean(a²)`` (``a`` clipped to the
    action space), reported as ``info["residual_cost"]``: a prior that keeps the policy at the
    constant unless leaving it pays (issue 15). The benchmark scores success, not this reward."""
    import gymnasium as gym
    import numpy as np

    class OffsetAction(gym.ActionWrapper):
        def __init__(self, env, offset, cost: float = 0.0):
            super().__init__(env)
            self.offset = np.asarray(offset, dtype=np.float32)
            self.cost = float(cost)

        def action(self, action):
            return np.clip(self.offset + np.asarray(action, dtype=np.float32), -1.0, 1.0)

        def step(self, action):
            obs, reward, terminated, truncated, info = super().step(action)
            if self.cost:
                a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
                charge = self.cost * float(np.mean(a * a))
                reward = float(reward) - charge
                info = {**info, "residual_cost": charge}
            return obs, reward, terminated, truncated, info

    return OffsetAction


def latest_save(out: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path] | None:
    """(model, vecnormalize) of the latest save in a run folder, by step count."""
    cands = []
    if (out / "model.zip").exists():
        steps = json.loads((out / "summary.json").read_text())["timesteps"] if (
            out / "summary.json").exists() else -1
        cands.append((steps, out / "model.zip", out / "vecnormalize.pkl"))
    for ck in (out / "checkpoints").glob("ppo_*_steps.zip"):
        m = re.search(r"ppo_(\d+)_steps", ck.name)
        vn = ck.with_name(f"ppo_vecnormalize_{m.group(1)}_steps.pkl")
        cands.append((int(m.group(1)), ck, vn))
    if not cands:
        return None
    _, model, vn = max(cands, key=lambda c: c[0])
    return model, vn


def restore_evaluations(eval_cb, path: pathlib.Path) -> None:
    """Give a resumed run's EvalCallback the evaluations and best score of the run so far.

    SB3 keeps them in memory only: without this, a resumed run would overwrite
    ``evaluations.npz`` with its own evaluations and take its first one as a new best, replacing
    a better ``best_model.zip``.
    """
    if not path.exists():
        return
    with np.load(path) as d:
        eval_cb.evaluations_timesteps = [int(t) for t in d["timesteps"]]
        eval_cb.evaluations_results = [list(r) for r in d["results"]]
        eval_cb.evaluations_length = [list(n) for n in d["ep_lengths"]]
        if "successes" in d:
            eval_cb.evaluations_successes = [list(r) for r in d["successes"]]
    if eval_cb.evaluations_results:
        eval_cb.best_mean_reward = float(max(np.mean(r) for r in eval_cb.evaluations_results))
        if hasattr(eval_cb, "best_key"):
            eval_cb.best_key = max(eval_cb.selection_keys())


def success_first_eval_callback(eval_env, n_eval_episodes: int, eval_freq: int, log_path: str,
                                on_new_best):
    """SB3's ``EvalCallback``, choosing the best model by success rate first, mean return
    second (issue 14), and rewinding a replayed suite before each evaluation, so that every
    evaluation walks the same episodes. ``on_new_best()`` saves the model."""
    from stable_baselines3.common.callbacks import EvalCallback

    class SuccessFirstEval(EvalCallback):
        def __init__(self) -> None:
            super().__init__(eval_env, n_eval_episodes=n_eval_episodes, eval_freq=eval_freq,
                             log_path=log_path, best_model_save_path=None, deterministic=True)
            self.best_key = (-np.inf, -np.inf)
            self.eval_s = 0.0  # wall time spent in evaluations [s]

        def selection_keys(self) -> list[tuple[float, float]]:
            succ = self.evaluations_successes or [[0.0]] * len(self.evaluations_results)
            return [(float(np.mean(s)), float(np.mean(r)))
                    for s, r in zip(succ, self.evaluations_results, strict=True)]

        def _on_step(self) -> bool:
            due = self.eval_freq > 0 and self.n_calls % self.eval_freq == 0
            if due and self.eval_env.has_attr("rewind"):
                self.eval_env.env_method("rewind")
            n = len(self.evaluations_results)
            t0 = time.perf_counter()
            cont = super()._on_step()
            if len(self.evaluations_results) > n:
                self.eval_s += time.perf_counter() - t0
                key = self.selection_keys()[-1]
                self.logger.record("eval/selection_success", key[0])
                if key > self.best_key:
                    self.best_key = key
                    on_new_best()
            return cont

    return SuccessFirstEval()


def time_shares_callback(eval_cb):
    """Where training's wall time goes: collecting rollouts (the environments, with the
    policy's forward passes), evaluating (``eval_cb``), and PPO's own work between rollouts
    (the gradient updates and logging). ``shares()`` gives the totals in seconds and PPO's and
    the evaluations' time as fractions of the environments' (issue 15: keep PPO's under 20%)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class TimeShares(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.rollout_s = self.update_s = 0.0
            self._t_start = self._t_end = None

        def _on_rollout_start(self) -> None:
            now = time.perf_counter()
            if self._t_end is not None:
                self.update_s += now - self._t_end
            self._t_start = now

        def _on_rollout_end(self) -> None:
            self._t_end = time.perf_counter()
            self.rollout_s += self._t_end - self._t_start

        def _on_step(self) -> bool:
            return True

        def shares(self) -> dict:
            env_s = max(self.rollout_s - eval_cb.eval_s, 1e-9)
            return dict(env_s=env_s, eval_s=eval_cb.eval_s, ppo_update_s=self.update_s,
                        ppo_share_of_env=self.update_s / env_s,
                        eval_share_of_env=eval_cb.eval_s / env_s)

    return TimeShares()


def progress_log_callback(every_s: float, eval_cb, total: int):
    """A callback that prints a progress line every ``every_s`` seconds and after each
    evaluation: steps done of ``total``, steps/s since start-up and the latest evaluation.

    For logs, CI and ``nohup``, where a progress bar is not drawn. Steps/s is measured from
    the end of the first rollout, so worker start-up and the first compilation do not count.
    """
    import time

    from stable_baselines3.common.callbacks import BaseCallback

    class ProgressLog(BaseCallback):
        def _on_training_start(self) -> None:
            self._t_start = self._t_last = time.time()
            self._warm = None  # (time, steps) at the end of the first rollout
            self._n_evals = len(eval_cb.evaluations_timesteps)

        def _on_rollout_end(self) -> None:
            if self._warm is None:
                self._warm = (time.time(), self.num_timesteps)

        def _on_step(self) -> bool:
            now = time.time()
            new_eval = len(eval_cb.evaluations_timesteps) > self._n_evals
            if new_eval or now - self._t_last >= every_s:
                self._n_evals = len(eval_cb.evaluations_timesteps)
                self._t_last = now
                print(self.line(now), flush=True)
            return True

        def line(self, now: float) -> str:
            done = self.num_timesteps
            text = f"steps {done:,}/{total:,} ({100 * done / max(total, 1):.0f}%)"
            if self._warm is not None and now > self._warm[0] and done > self._warm[1]:
                rate = (done - self._warm[1]) / (now - self._warm[0])
                text += f", {rate:.0f} steps/s, about {(total - done) / rate / 60:.0f} min left"
            else:
                text += f", starting up ({now - self._t_start:.0f} s)"
            if eval_cb.evaluations_timesteps:
                res = eval_cb.evaluations_results[-1]
                text += (f", eval at {eval_cb.evaluations_timesteps[-1]:,}: return "
                         f"{np.mean(res):.1f} +/- {np.std(res):.1f}")
            return text

    return ProgressLog()
