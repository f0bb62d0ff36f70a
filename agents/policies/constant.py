"""Constant gains: one fixed residual action for the whole episode, from a small JSON file.

The simplest honest contender for a learned policy (``agents.search`` finds the best one).
"""

from __future__ import annotations

import json
import os
import pathlib

import numpy as np


class ConstantPolicy:
    """A fixed residual action, loaded from a small JSON file."""

    def __init__(self, action, name: str = "constant") -> None:
        a = np.asarray(action, dtype=np.float32)
        if a.shape != (6,) or not np.all(np.isfinite(a)):
            raise ValueError(f"a constant policy needs 6 finite numbers, got {action!r}")
        self.action = np.clip(a, -1, 1)
        self.name = name
        self.files = ()  # the files that define it (``load`` sets its JSON file)

    @classmethod
    def load(cls, path: str | os.PathLike) -> ConstantPolicy:
        path = pathlib.Path(path)
        try:
            data = json.loads(path.read_text())
            policy = cls(data["action"], name=f"constant:{path.name}")
            policy.files = (path,)
            return policy
        except FileNotFoundError:
            raise FileNotFoundError(f"{path}: no such constant-gains file") from None
        except (json.JSONDecodeError, KeyError, TypeError) as e:
            raise ValueError(f"{path}: not a constant-gains file ({e}); expected "
                             '{"action": [6 numbers], ...}') from None

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        if obs.ndim == 2:
            return np.repeat(self.action[None], obs.shape[0], axis=0), state
        return self.action.copy(), state
