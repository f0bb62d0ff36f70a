"""A fixed suite replayed as an environment: the same episodes at every evaluation.

``SuiteEnv`` wraps ``BipedSlope-v0`` so that its resets walk a list of ``EpisodeSpec`` in
order (each with its terrain, conditions and seed), cycling; ``rewind()`` starts the list
again. ``train.py`` evaluates on it, so that every evaluation of every run sees exactly the
same ``val`` episodes: with a handful of fresh episodes per evaluation, model selection would
pick noise.
"""

from __future__ import annotations

import gymnasium as gym

from .spec import EpisodeSpec

__all__ = ["SuiteEnv", "StratifiedTrainEnv", "suite_course_steps"]


def suite_course_steps(specs: list[EpisodeSpec], default: int = 10) -> int:
    """The one course length of a suite (``ValueError`` if its episodes differ)."""
    steps = {int(s.conditions.get("course_steps", default)) for s in specs}
    if len(steps) != 1:
        raise ValueError(f"a replayed suite needs one course length, got {sorted(steps)}")
    return steps.pop()


class SuiteEnv(gym.Wrapper):
    """Resets walk ``specs`` in order; the env must be made with the suite's course length."""

    def __init__(self, env: gym.Env, specs: list[EpisodeSpec]) -> None:
        super().__init__(env)
        if not specs:
            raise ValueError("SuiteEnv needs at least one episode")
        steps = suite_course_steps(specs)
        if env.unwrapped.course_steps != steps:
            raise ValueError(f"the suite's courses are {steps} steps, the env's "
                             f"{env.unwrapped.course_steps}")
        self.specs = list(specs)
        self.index = 0

    def rewind(self) -> None:
        """The next reset is the suite's first episode."""
        self.index = 0

    def reset(self, *, seed=None, options=None):
        spec = self.specs[self.index % len(self.specs)]
        self.index += 1
        cond = {k: v for k, v in spec.conditions.items() if k != "course_steps"}
        obs, info = self.env.reset(seed=spec.seed, options={"terrain": spec.terrain,
                                                             "conditions": cond})
        info["episode_label"], info["episode_cell"] = spec.label, spec.cell
        return obs, info


class StratifiedTrainEnv(gym.Wrapper):
    """Each reset draws a fresh episode from the stratified distribution (``stratified.
    draw_episode``): what learners sample, the cells of ``val``, ``dev`` and ``heldout`` drawn
    alike but from the env's own seeded generator, so never their episodes
    (``change_fraction``, ``patch_fraction`` and ``t_band_weights`` set the odds, ``design`` the
    changing courses). Make the env with ``course_steps=stratified.COURSE_STEPS``. Named in a
    config's ``env_wrapper`` (rl-zoo's key), ``train.py`` applies it to the training envs only.
    """

    def __init__(self, env: gym.Env, change_fraction: float = 0.125,
                 patch_fraction: float = 0.0,
                 t_band_weights: tuple[float, ...] | None = None, design: int = 1) -> None:
        super().__init__(env)
        from .stratified import COURSE_STEPS, band_weights

        if env.unwrapped.course_steps != COURSE_STEPS:
            raise ValueError(f"StratifiedTrainEnv: make the env with course_steps="
                             f"{COURSE_STEPS}, not {env.unwrapped.course_steps}")
        self.change_fraction, self.patch_fraction = change_fraction, patch_fraction
        self.design = design
        self.t_band_weights = None if t_band_weights is None else \
            tuple(band_weights(t_band_weights))
        self._rng = None

    def reset(self, *, seed=None, options=None):
        import numpy as np

        from .stratified import draw_episode

        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        spec = draw_episode(self._rng, self.change_fraction, self.patch_fraction,
                            self.t_band_weights, self.design)
        cond = {k: v for k, v in spec.conditions.items() if k != "course_steps"}
        obs, info = self.env.reset(seed=int(self._rng.integers(2**31)),
                                   options={"terrain": spec.terrain, "conditions": cond})
        info["episode_cell"] = spec.cell
        return obs, info
