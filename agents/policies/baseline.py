"""The hand-tuned controller as a policy: the zero residual, with an SB3-style ``predict``."""

from __future__ import annotations

import numpy as np


class BaselinePolicy:
    """Always the zero action: gains exactly as in ``params.Gains``."""

    name = "baseline"
    files = ()  # defined by params.Gains alone

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        shape = (obs.shape[0], 6) if obs.ndim == 2 else (6,)
        return np.zeros(shape, dtype=np.float32), state
