"""An asymmetric actor-critic (the online-tuning study's lever): the critic sees the true conditions, the actor
does not.

Teacher-student and asymmetric actor-critic locomotion work gives the value function what the
simulator knows, because the return of an episode depends on the ground and the load far more
than on anything the robot has sensed yet: without them the critic's error (and the variance of
PPO's advantages) is mostly the unknown condition. Only the critic may see them. Here:

- ``PrivilegedObservation`` (a Gymnasium wrapper, training only) appends ``PRIVILEGED`` to the
  env's observation: the true inclination under the support foot and 0.2 m ahead of the hip
  [deg / 10], the payload on the torso now [kg / 5] (a load picked up mid-course included) and
  the friction under the support foot. They come from the plant and the terrain, never from
  the controller.
- ``AsymmetricActorCriticPolicy`` is SB3's ``ActorCriticPolicy`` with separate feature
  extractors: the critic's flattens the whole observation, the actor's multiplies the
  privileged entries by zero (SB3's ``MlpExtractor`` needs one feature size for both). The
  actor's output therefore cannot depend on them (``tests/test_privileged.py`` checks it), and
  the benchmark gives them as zeros (``agents/sb3.py``).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

__all__ = ["PRIVILEGED", "PrivilegedObservation", "AsymmetricActorCriticPolicy", "truth"]

# what the critic sees beyond the actor's observation, each scaled to about unit size
PRIVILEGED = ("slope_support_deg_10", "slope_ahead_deg_10", "payload_kg_5", "friction_support")
AHEAD_M = 0.2  # "ahead": this far in front of the hip [m]


def truth(env: gym.Env) -> np.ndarray:
    """``PRIVILEGED`` for the env's current state (ground truth: the plant and the terrain)."""
    base = env.unwrapped
    p, w = base.sim.plant, base.sim.walker
    sup_x = p.sole_point("LR"[w.support])[0]
    return np.array([p.terrain.angle_deg(sup_x) / 10.0,
                     p.terrain.angle_deg(p.hip_x_m() + AHEAD_M) / 10.0,
                     p.payload_kg / 5.0,
                     p.friction_at(sup_x)], np.float32)


class PrivilegedObservation(gym.Wrapper):
    """The env's observation with ``PRIVILEGED`` appended (for a training-only critic)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        space = env.observation_space
        n = len(PRIVILEGED)
        self.observation_space = gym.spaces.Box(
            np.concatenate([space.low, np.full(n, -np.inf, np.float32)]),
            np.concatenate([space.high, np.full(n, np.inf, np.float32)]), dtype=np.float32)

    def _obs(self, obs):
        return np.concatenate([obs, truth(self.env)]).astype(np.float32)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self._obs(obs), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._obs(obs), reward, terminated, truncated, info


class MaskPrivileged(BaseFeaturesExtractor):
    """The observation, flattened, with the last ``n_privileged`` entries zeroed."""

    def __init__(self, observation_space: gym.spaces.Box, n_privileged: int) -> None:
        n = int(np.prod(observation_space.shape))
        super().__init__(observation_space, features_dim=n)
        mask = th.ones(n)
        mask[n - n_privileged:] = 0.0
        self.register_buffer("mask", mask)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return th.flatten(observations, start_dim=1) * self.mask


class AsymmetricActorCriticPolicy(ActorCriticPolicy):
    """``ActorCriticPolicy`` whose actor never sees the last ``n_privileged`` observations."""

    def __init__(self, *args, n_privileged: int = len(PRIVILEGED), **kwargs) -> None:
        kwargs["share_features_extractor"] = False
        self.n_privileged = n_privileged
        super().__init__(*args, **kwargs)
        # the actor's features: the critic's with the privileged entries zeroed (same size)
        self.pi_features_extractor = MaskPrivileged(self.observation_space, n_privileged)
        self.features_extractor = self.pi_features_extractor

    def _get_constructor_parameters(self) -> dict:
        data = super()._get_constructor_parameters()
        data["n_privileged"] = self.n_privileged
        return data
