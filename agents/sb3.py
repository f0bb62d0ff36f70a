"""A saved PPO run as a policy: the model, its observation statistics and its env settings.

``SB3Policy(path)`` takes a ``train.py`` run folder (``best_model.zip`` or ``model.zip`` with its
VecNormalize statistics beside it) or a model ``.zip``. It checks the model against the env's
spaces, applies a residual run's ``action_offset.json``, and carries the settings that belong to
the policy (``POLICY_ENV_KWARGS``: what it observes and how often it acts) from the run's
``config.yml``. A RecurrentPPO model (sb3-contrib, ``policy: MlpLstmPolicy``) is recognised from
its archive and loaded as such; its LSTM state is carried by whoever calls ``predict`` (the
benchmark's episode loop does). Loading an SB3 model unpickles it and runs its code: load only
files you trust.
"""

from __future__ import annotations

import json
import pathlib
import pickle
import zipfile

import numpy as np

__all__ = ["PolicyError", "SB3Policy", "POLICY_ENV_KWARGS"]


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
    stem = "best_vecnormalize.pkl" if path.name.startswith("best") else "vecnormalize.pkl"
    s = path.with_name(stem)
    return path, s if s.exists() else None


# env settings that belong to the policy (what it observes and how often it acts), taken from
# the config.yml a train.py run wrote beside the model; the task conditions are the suite's
POLICY_ENV_KWARGS = ("controller_obs", "step_obs", "decision", "decision_period_s", "gain_ratio")


def _run_config(folder: pathlib.Path) -> dict:
    """The ``config`` a train.py run wrote beside its model (empty without one)."""
    cfg = folder / "config.yml"
    if not cfg.exists():
        return {}
    import yaml

    try:
        config = (yaml.safe_load(cfg.read_text()) or {}).get("config", {}) or {}
    except (yaml.YAMLError, AttributeError) as e:
        raise PolicyError(f"{cfg}: corrupted run config: {e}") from None
    if not isinstance(config, dict):
        raise PolicyError(f"{cfg}: corrupted run config: its config is not a mapping")
    return config


def _policy_env_kwargs(config: dict) -> dict:
    env_kwargs = config.get("env_kwargs") or {}
    return {k: env_kwargs[k] for k in POLICY_ENV_KWARGS if k in env_kwargs}


def _algo(model_path: pathlib.Path):
    """PPO, or RecurrentPPO when the archive's policy class is sb3-contrib's recurrent one."""
    from agents.ppo import algo_class

    try:
        with zipfile.ZipFile(model_path) as z:
            data = json.loads(z.read("data"))
        module = data["policy_class"]["__module__"]
    except (KeyError, ValueError, TypeError, zipfile.BadZipFile):
        return algo_class("MlpPolicy")  # PPO.load gives the clear error below
    return algo_class("MlpLstmPolicy" if "recurrent" in module else "MlpPolicy")


class SB3Policy:
    """A saved PPO model with the observation normalization it was trained with."""

    def __init__(self, path: str, teacher: bool = False) -> None:
        model_path, stats_path = _sb3_paths(pathlib.Path(path))
        config = _run_config(model_path.parent)
        self.env_kwargs = _policy_env_kwargs(config)
        from biped_slope_env.env import CONTROLLER_OBS_SIZE, OBS_SIZE, STEP_OBS_SIZE

        n_obs = STEP_OBS_SIZE if self.env_kwargs.get("step_obs") else \
            CONTROLLER_OBS_SIZE if self.env_kwargs.get("controller_obs") else OBS_SIZE
        # a teacher (agents/teacher.py): its actor reads the truth, so only a diagnostic walks it
        self.env_wrapper = None
        is_teacher = bool(config.get("privileged_actor"))
        if is_teacher and not teacher:
            raise PolicyError(f"{path}: a teacher (privileged_actor): its actor reads the true "
                              "slope, payload and friction, so it never walks the benchmark (a "
                              "diagnostic: teacher:PATH in benchmarks/changing_screen.py)")
        if teacher and not is_teacher:
            raise PolicyError(f"teacher:{path}: not a teacher's run (its config has no "
                              "privileged_actor)")
        if teacher:
            from agents.privileged import PRIVILEGED, PrivilegedObservation

            n_obs += len(PRIVILEGED)
            self.env_wrapper = PrivilegedObservation
        if not zipfile.is_zipfile(model_path):
            raise PolicyError(f"{model_path}: corrupted or not an SB3 model (not a zip archive)")
        try:
            self.model = _algo(model_path).load(str(model_path), device="cpu")
        except Exception as e:  # noqa: BLE001  (any unpickling failure means a bad file)
            raise PolicyError(f"{model_path}: cannot be loaded as an SB3 PPO model: {e}") from None
        shape = self.model.observation_space.shape
        # an asymmetric actor-critic (agents/privileged.py): the critic's extra inputs are the
        # true conditions, which the benchmark never gives; its actor ignores them (zeros here)
        self.n_pad = getattr(self.model.policy, "n_privileged", 0)
        n_obs += self.n_pad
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
        self.name = f"{'teacher' if teacher else 'ppo'}:{model_path.parent.name}/{model_path.stem}"
        self.offset = None  # a residual policy's fixed action (train.py --action-offset)
        off = model_path.parent / "action_offset.json"
        if off.exists():
            try:
                self.offset = np.asarray(json.loads(off.read_text())["action"], np.float32)
            except (json.JSONDecodeError, KeyError, TypeError) as e:
                raise PolicyError(f"{off}: corrupted action offset: {e}") from None
            if self.offset.shape != (6,):
                raise PolicyError(f"{off}: the offset must hold 6 numbers")

    def _pad(self, obs):
        obs = np.asarray(obs, np.float32)
        if self.n_pad and obs.shape[-1] == self.model.observation_space.shape[0] - self.n_pad:
            obs = np.concatenate([obs, np.zeros(obs.shape[:-1] + (self.n_pad,), np.float32)], -1)
        return obs

    def normalize_obs(self, obs):
        obs = self._pad(obs)
        return obs if self.vecnormalize is None else self.vecnormalize.normalize_obs(obs)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, state = self.model.predict(self._pad(observation), state, episode_start,
                                           deterministic)
        if self.offset is not None:
            action = np.clip(self.offset + action, -1.0, 1.0)
        return action, state
