"""A saved SB3 run as a policy: the model, its observation statistics and its env settings.

``SB3Policy(path)`` takes a ``train.py`` run folder (``best_model.zip`` or ``model.zip`` with its
VecNormalize statistics beside it) or a model ``.zip``. It checks the model against the env's
spaces, carries the settings that belong to the policy (``POLICY_ENV_KWARGS``: what it observes
and how often it acts) from the run's ``config.yml``, and, for a residual run, adds its base
(``action_offset.json``, constant or schedule gains) to the model's action. ``predict`` takes the
raw observation, as every policy's does. PPO, RecurrentPPO, SAC and TQC archives are told apart
by their policy class; a recurrent policy's LSTM state is carried by whoever calls ``predict``.
Loading an SB3 model unpickles it and runs its code: load only files you trust.
"""

from __future__ import annotations

import json
import pathlib
import pickle
import re
import zipfile

import numpy as np

__all__ = ["PolicyError", "SB3Policy", "POLICY_ENV_KWARGS", "OFFSET_FILE"]

OFFSET_FILE = "action_offset.json"  # a residual run's base gains, beside its model
# env settings that belong to the policy (what it observes and how often it acts), taken from
# the config.yml a train.py run wrote beside the model; the task conditions are the suite's
POLICY_ENV_KWARGS = ("controller_obs", "step_obs", "decision", "decision_period_s", "gain_ratio")


class PolicyError(ValueError):
    """A policy file that is missing, corrupted or does not fit the env."""


def _sb3_paths(path: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path | None]:
    if path.is_dir():
        for name, stats in (("best_model.zip", "best_vecnormalize.pkl"),
                            ("model.zip", "vecnormalize.pkl")):
            if (path / name).exists():
                s = path / stats
                if not s.exists():
                    s = path / "vecnormalize.pkl"
                return path / name, s if s.exists() else None
        raise PolicyError(f"{path}: no best_model.zip or model.zip in this folder")
    if not path.exists():
        raise PolicyError(f"{path}: no such file or folder")
    checkpoint = re.fullmatch(r"(.+)_(\d+)_steps\.zip", path.name)
    if checkpoint:  # CheckpointCallback's names: model_N_steps.zip, model_vecnormalize_N_steps.pkl
        stem = f"{checkpoint[1]}_vecnormalize_{checkpoint[2]}_steps.pkl"
    else:
        stem = "best_vecnormalize.pkl" if path.name.startswith("best") else "vecnormalize.pkl"
    s = path.with_name(stem)
    return path, s if s.exists() else None


def _run_folder(model_path: pathlib.Path) -> pathlib.Path:
    """The train.py run a model belongs to: its folder, or its checkpoints' parent."""
    parent = model_path.parent
    if parent.name == "checkpoints" and (parent.parent / "config.yml").exists():
        return parent.parent
    return parent


def _run_config(folder: pathlib.Path) -> dict:
    """The ``config`` a train.py run wrote beside its model (empty without one)."""
    cfg = folder / "config.yml"
    if not cfg.exists():
        return {}
    import yaml

    try:
        config = (yaml.safe_load(cfg.read_text()) or {}).get("config", {}) or {}
    except (yaml.YAMLError, AttributeError) as e:
        from biped_slope_env.fileio import yaml_error_text

        raise PolicyError(f"{cfg}: corrupted run config: {yaml_error_text(e)}") from None
    if not isinstance(config, dict):
        raise PolicyError(f"{cfg}: corrupted run config: its config is not a mapping")
    return config


def _algo(model_path: pathlib.Path):
    """The algorithm class that saved the archive, from its policy class's module."""
    from .algos import algo_class

    try:
        with zipfile.ZipFile(model_path) as z:
            data = json.loads(z.read("data"))
        module = data["policy_class"]["__module__"]
    except (KeyError, ValueError, TypeError, zipfile.BadZipFile):
        return algo_class("ppo")  # PPO.load gives the clear error below
    if "recurrent" in module:
        return algo_class("ppo", "MlpLstmPolicy")
    for algo in ("tqc", "sac"):
        if f".{algo}." in module:
            return algo_class(algo)
    return algo_class("ppo")


class SB3Policy:
    """A saved SB3 model with the observation normalization it was trained with."""

    def __init__(self, path: str) -> None:
        from biped_slope_env.observation import observation_size

        model_path, stats_path = _sb3_paths(pathlib.Path(path))
        run = _run_folder(model_path)
        env_kwargs = (_run_config(run).get("env_kwargs") or {})
        self.env_kwargs = {k: env_kwargs[k] for k in POLICY_ENV_KWARGS if k in env_kwargs}
        n_obs = observation_size(bool(self.env_kwargs.get("controller_obs")),
                                 bool(self.env_kwargs.get("step_obs")))
        if not zipfile.is_zipfile(model_path):
            raise PolicyError(f"{model_path}: corrupted or not an SB3 model (not a zip archive)")
        try:
            self.model = _algo(model_path).load(str(model_path), device="cpu")
        except Exception as e:  # noqa: BLE001  (any unpickling failure means a bad file)
            raise PolicyError(f"{model_path}: cannot be loaded as an SB3 model: {e}") from None
        shape = self.model.observation_space.shape
        if shape != (n_obs,):
            raise PolicyError(f"{model_path}: the model expects observations of shape {shape}, "
                              f"BipedSlope-v0 gives ({n_obs},): trained on another env or "
                              "version")
        if self.model.action_space.shape != (6,):
            raise PolicyError(f"{model_path}: the model's actions have shape "
                              f"{self.model.action_space.shape}, BipedSlope-v0 takes (6,)")
        self.vecnormalize = None
        if stats_path is not None:
            try:
                with open(stats_path, "rb") as f:
                    self.vecnormalize = pickle.load(f)
                mean = self.vecnormalize.obs_rms.mean
            except Exception as e:  # noqa: BLE001
                raise PolicyError(f"{stats_path}: corrupted VecNormalize statistics: {e}") from None
            if mean.shape != (n_obs,):
                raise PolicyError(f"{stats_path}: statistics for observations of shape "
                                  f"{mean.shape}, BipedSlope-v0 gives ({n_obs},)")
        algo = type(self.model).__name__.lower().removeprefix("recurrent")  # ppo, sac, tqc
        self.name = f"{algo}:{run.name}/{model_path.stem}"
        self.base = None  # a residual run's base gains (train.py's action_offset)
        off = run / OFFSET_FILE
        # the files that define it: weights, observation statistics, base gains
        self.files = tuple(p for p in (model_path, stats_path, off) if p is not None
                           and p.exists())
        if off.exists():
            from .gains import load_gains

            try:
                self.base = load_gains(off)
            except (ValueError, FileNotFoundError) as e:
                raise PolicyError(f"{off}: corrupted action offset: {e}") from None

    @property
    def offset(self) -> np.ndarray | None:
        """A constant base's action (None for no base or a schedule)."""
        return getattr(self.base, "action", None)

    def normalize(self, obs):
        obs = np.asarray(obs, np.float32)
        return obs if self.vecnormalize is None else self.vecnormalize.normalize_obs(obs)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, state = self.model.predict(self.normalize(observation), state, episode_start,
                                           deterministic)
        if self.base is not None:
            base, _ = self.base.predict(observation)
            action = np.clip(base + action, -1.0, 1.0)
        return action, state
