"""The environments a learner steps: vectorized, monitored, wrapped as its config says.

``make_vec_env`` builds ``n_envs`` ``BipedSlope-v0`` envs (``SubprocVecEnv`` started with
``workers.START_METHOD``, never ``fork``, or ``DummyVecEnv`` for one), each seeded ``seed + i``
and wrapped, innermost first, in:

1. SB3's ``Monitor`` (episode returns and lengths, the env's own reward), timed by
   ``SimClock``;
2. the config's ``env_wrapper`` (training envs only: where their episodes come from, e.g.
   ``benchmark.suite_env.StratifiedTrainEnv``), or, for evaluation, ``SuiteEnv`` replaying a
   fixed suite;
3. ``ResidualAction``: the policy acts as a residual around a base (a config's
   ``action_offset``: constant or schedule gains);
4. the config's ``learning_wrapper`` (training and evaluation alike: reward shaping such as
   ``ResidualCost``, which the benchmark never applies).
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

from agents.harness.workers import START_METHOD

from .config import ENV_ID, build

__all__ = ["QUALIFIED_ID", "make_vec_env", "ResidualAction", "ResidualCost", "SimClock",
           "wrap_env"]

QUALIFIED_ID = f"biped_slope_env:{ENV_ID}"  # imports the package in worker processes


class SimClock(gym.Wrapper):
    """Seconds spent inside the wrapped env's ``step`` and ``reset`` (``sim_seconds``), and the
    control ticks simulated (``sim_ticks``): how a run's time splits between simulation and
    learner (``callbacks.time_shares_callback``)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.sim_seconds = 0.0

    @property
    def sim_ticks(self) -> int:
        return self.env.unwrapped.sim.ticks

    def reset(self, **kwargs):
        t0 = time.perf_counter()
        try:
            return self.env.reset(**kwargs)
        finally:
            self.sim_seconds += time.perf_counter() - t0

    def step(self, action):
        t0 = time.perf_counter()
        try:
            return self.env.step(action)
        finally:
            self.sim_seconds += time.perf_counter() - t0


class ResidualAction(gym.Wrapper):
    """The policy's action ``a`` is a residual around a base policy's: the env receives
    ``clip(base(obs) + a, -1, 1)``, ``base`` a gains file's policy (``agents.policies.
    load_gains``): a constant, or a schedule over what the controller knows."""

    def __init__(self, env: gym.Env, base) -> None:
        super().__init__(env)
        self.base = base
        self._obs = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        return obs, info

    def step(self, action):
        base, _ = self.base.predict(self._obs)
        a = np.clip(base + np.asarray(action, dtype=np.float32), -1.0, 1.0)
        obs, reward, terminated, truncated, info = self.env.step(a)
        self._obs = obs
        return obs, reward, terminated, truncated, info


class ResidualCost(gym.Wrapper):
    """Each decision's reward lowered by ``cost × mean(a²)`` for the policy's own action ``a``
    (clipped to the action space): outside ``ResidualAction`` that is the residual, so leaving
    the base costs unless it pays. Reported as ``info["residual_cost"]``."""

    def __init__(self, env: gym.Env, cost: float = 1.0) -> None:
        if not (isinstance(cost, (int, float)) and np.isfinite(cost) and cost >= 0):
            raise ValueError(f"ResidualCost: cost must be a number >= 0, got {cost!r}")
        super().__init__(env)
        self.cost = float(cost)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self.cost:
            a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
            charge = self.cost * float(np.mean(a * a))
            reward = float(reward) - charge
            info = {**info, "residual_cost": charge}
        return obs, reward, terminated, truncated, info


def wrap_env(env, env_wrapper=(), suite=None, base_path=None, learning_wrapper=()):
    """The wrappers of the module docstring, around one monitored env (timed by ``SimClock``)."""
    env = SimClock(env)
    env = build(list(env_wrapper), env) if env_wrapper else env
    if suite is not None:
        from biped_slope_env.benchmark.suite_env import SuiteEnv

        env = SuiteEnv(env, suite)
    if base_path is not None:
        from agents.policies.gains import load_gains

        env = ResidualAction(env, load_gains(base_path))
    return build(list(learning_wrapper), env) if learning_wrapper else env


def make_vec_env(env_kwargs: dict, n_envs: int, seed: int, *, env_wrapper=(), suite=None,
                 base_path=None, learning_wrapper=()):
    """Vectorized, monitored BipedSlope-v0 envs, each seeded ``seed + i`` and wrapped
    (``wrap_env``): ``env_wrapper`` and ``learning_wrapper`` are a config's lists of
    ``[module.Class, kwargs]``, ``suite`` a list of ``EpisodeSpec`` every env replays in order,
    ``base_path`` the gains file of a residual's base."""
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    wrap = {"wrapper_class": wrap_env,
            "wrapper_kwargs": {"env_wrapper": list(env_wrapper), "suite": suite,
                               "base_path": None if base_path is None else str(base_path),
                               "learning_wrapper": list(learning_wrapper)}}
    cls = SubprocVecEnv if n_envs > 1 else DummyVecEnv
    # never fork a parent that runs torch's threads (agents.harness.workers)
    vec_kwargs = {"start_method": START_METHOD} if n_envs > 1 else None
    return sb3_make_vec_env(QUALIFIED_ID, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs,
                            vec_env_cls=cls, vec_env_kwargs=vec_kwargs, **wrap)
