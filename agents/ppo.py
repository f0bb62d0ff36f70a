"""PPO set-up from one documented config (``agents/ppo.yml``, rl-baselines3-zoo's format).

- ``load_config``: the hyperparameters, ``policy_kwargs`` and ``normalize`` parsed as the zoo
  does, and ``env_kwargs`` (the training distribution);
- ``make_vec_env``: ``SubprocVecEnv`` (or ``DummyVecEnv`` for one env) with ``Monitor``, wrapped
  in ``VecNormalize``;
- ``make_model``: PPO that starts at the baseline (action mean near zero, small std).
"""

from __future__ import annotations

import copy
import pathlib

import yaml

ENV_ID = "BipedSlope-v0"
QUALIFIED_ID = "biped_slope_env:BipedSlope-v0"  # imports the package in worker processes
DEFAULT_CONFIG = pathlib.Path(__file__).with_name("ppo.yml")
_ZOO_ONLY = ("n_envs", "n_timesteps", "normalize", "env_kwargs", "policy")


def _eval_dict(text: str, key: str) -> dict:
    try:
        value = eval(text, {"__builtins__": {}}, {"dict": dict})  # the zoo's own convention
    except Exception as e:  # noqa: BLE001
        raise ValueError(f"{key}: cannot parse {text!r}: {e}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{key} must be a dict(...) expression, got {text!r}")
    return value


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
    }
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
    cfg["hyperparams"] = hyper
    cfg["env_kwargs"] = {k: tuple(v) if isinstance(v, list) else v
                         for k, v in cfg["env_kwargs"].items()}
    return cfg


def make_vec_env(env_kwargs: dict, n_envs: int, seed: int, normalize: dict | None = None,
                 training: bool = True, action_offset=None):
    """Vectorized, monitored (and normalized) BipedSlope-v0 envs, each seeded ``seed + i``;
    with ``action_offset``, the policy acts as a residual around that fixed action."""
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    cls = SubprocVecEnv if n_envs > 1 else DummyVecEnv
    wrap = {} if action_offset is None else {
        "wrapper_class": offset_wrapper_class(), "wrapper_kwargs": {"offset": list(action_offset)}}
    venv = sb3_make_vec_env(QUALIFIED_ID, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs,
                            vec_env_cls=cls, **wrap)
    if normalize is not None:
        venv = VecNormalize(venv, training=training, **normalize)
        if not training:
            venv.norm_reward = False
    return venv


def make_model(cfg: dict, venv, seed: int, tensorboard_log: str | None = None):
    from stable_baselines3 import PPO

    return PPO(cfg["policy"], venv, seed=seed, tensorboard_log=tensorboard_log, verbose=0,
               device="cpu", **cfg["hyperparams"])


def atomic_save_model(model, path: str | pathlib.Path) -> None:
    """``model.save`` through a temporary file and a rename: a crash never leaves half a zip."""
    import os

    path = pathlib.Path(path)
    tmp = path.with_name(f".{path.stem}.tmp.zip")
    model.save(str(tmp))
    os.replace(tmp, path)


def atomic_save_vecnormalize(vecnormalize, path: str | pathlib.Path) -> None:
    import os

    path = pathlib.Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    vecnormalize.save(str(tmp))
    os.replace(tmp, path)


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


def offset_wrapper_class():
    """A Gymnasium ActionWrapper: the policy's action is a residual around a fixed action c,
    ``a_env = clip(c + a, -1, 1)`` (e.g. the best constant gains, agents/constant.py)."""
    import gymnasium as gym
    import numpy as np

    class OffsetAction(gym.ActionWrapper):
        def __init__(self, env, offset):
            super().__init__(env)
            self.offset = np.asarray(offset, dtype=np.float32)

        def action(self, action):
            return np.clip(self.offset + np.asarray(action, dtype=np.float32), -1.0, 1.0)

    return OffsetAction
