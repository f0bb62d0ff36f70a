"""Evaluation suites: the episodes every policy runs (terrain, task conditions, seed).

A *suite* is a list of episode specs (terrain + task conditions). Every policy runs the same
seeded episodes, so their scores compare episode by episode.

Suites: the terrain sets of ``terrain.SLOPE_SETS`` and the seeded random ``test`` set at the
paper's conditions; ``train`` (the training distribution, conditions included); and ``hard``,
which mixes the conditions where the hand-tuned gains struggle (fast gaits, a payload, a steep
slope).

Perturbed episodes (the default): a fixed terrain walked without noise gives the same episode
for every seed, so twelve "episodes" of a four-terrain set are four results counted three times
and a confidence interval over them means nothing. Each episode of a named suite therefore draws its
own physical nuisances (``PERTURBATION``): every slope's start and angle jittered, and the friction.
Episodes are then
independent draws around the named terrains, and the intervals are honest. ``exact`` turns this
off (the paper's own case, bit for bit).

Sensor noise is not among the nuisances: measured on the paper's slope, 0.5 N of touch-force
noise makes the hand-tuned controller take single-tick spikes for landings (estimates up to 12°
off against 7.18°) unless the touch debounce is on (``RobotParams.touch_debounce_s``; 2 ms gives
the noise-free precision, ``benchmarks/sensor_noise.py``). The debounce is off by default, so
the published results stay reproducible, and the benchmark keeps exact sensors. The env's
``encoder_noise_rad`` and ``touch_noise_n`` conditions study noise.
"""

from __future__ import annotations

import math

import numpy as np

from ..params import DEFAULT_PARAMS, GaitParams
from ..terrain import SLOPE_SETS, Terrain, sample_terrain, slope_set
from .spec import PERTURBATION, EpisodeSpec, perturbed, with_conditions, with_course
from .stratified import stratified_suite

__all__ = ["EpisodeSpec", "suite", "perturbed", "PERTURBATION", "SUITE_NAMES", "course_reach_m",
           "unreached_segments", "with_course", "with_conditions", "STRATIFIED", "HELD_OUT"]


_HARD = (
    ("T=1.0 s, flat", [], {"step_period_s": 1.0}),
    ("T=1.5 s, flat", [], {"step_period_s": 1.5}),
    ("5 kg, T=1.5 s, flat", [], {"step_period_s": 1.5, "payload_kg": 5.0}),
    ("+30 deg", [(0.22, 30.0)], {}),
    ("+15 deg, T=1.0 s", [(0.22, 15.0)], {"step_period_s": 1.0}),
    ("5 kg, +7.18 deg", [(0.22, 7.18)], {"payload_kg": 5.0}),
)

SUITE_NAMES = (*SLOPE_SETS, "test", "val", "val_changing", "select", "dev", "dev2", "final",
               "train", "hard")
# built by ``stratified.stratified_suite`` and ``final.final_suite`` (their own seeds)
STRATIFIED = ("val", "val_changing", "select", "dev", "dev2", "final")
# walked once per final policy (``evaluate.py --final``, recorded in the held-out ledger)
HELD_OUT = ("final",)


def suite(name: str, episodes: int, seed: int = 0, train_conditions: dict | None = None,
          perturb: bool = True) -> list[EpisodeSpec]:
    """``episodes`` seeded specs of a named suite (its terrains taken in turn).

    ``val``, ``val_changing``, ``dev``, ``dev2`` and ``final`` are the stratified suites
    (``stratified.py``, ``final.py``): fixed episodes of their own seeds, whatever
    ``episodes``, ``seed`` and ``perturb`` say.

    With ``perturb`` each episode of a named suite (not ``train``, which is random anyway) gets
    its own draw of ``PERTURBATION``; without it, the terrains and conditions are exact.
    """
    if name == "final":
        from .final import final_suite

        return final_suite()
    if name in STRATIFIED:
        return stratified_suite(name)
    specs = _suite(name, episodes, seed, train_conditions)
    if not perturb or name == "train":
        return specs
    rng = np.random.default_rng([seed, 1])  # its own stream: the exact specs stay the same
    return [perturbed(spec, rng) for spec in specs]


def _suite(name: str, episodes: int, seed: int,
           train_conditions: dict | None) -> list[EpisodeSpec]:
    if episodes < 1:
        raise ValueError(f"episodes = {episodes}: must be >= 1")
    rng = np.random.default_rng(seed)
    seeds = rng.integers(0, 2**31 - 1, episodes)
    if name == "hard":
        return [EpisodeSpec(Terrain(_HARD[i % len(_HARD)][1]), dict(_HARD[i % len(_HARD)][2]),
                            int(seeds[i]), _HARD[i % len(_HARD)][0]) for i in range(episodes)]
    if name == "train":
        cond = dict(train_conditions or {})
        specs = []
        for i in range(episodes):
            drawn = {k: (float(rng.uniform(*v)) if isinstance(v, (tuple, list)) else v)
                     for k, v in cond.items() if k != "slope_set"}
            specs.append(EpisodeSpec(sample_terrain(rng), drawn, int(seeds[i]), "train"))
        return specs
    if name not in SUITE_NAMES:
        raise ValueError(f"unknown slope set {name!r}: choose one of {', '.join(SUITE_NAMES)}")
    terrains = slope_set(name, n_random=max(episodes, 8)) if name in ("test", "val") else \
        slope_set(name)
    return [EpisodeSpec(terrains[i % len(terrains)], {}, int(seeds[i]),
                        _label(terrains[i % len(terrains)])) for i in range(episodes)]


def _label(t: Terrain) -> str:
    return ",".join(f"{x:g}:{a:g}" for x, a in t.segments) or "flat"


def course_reach_m(steps: int, gait: GaitParams = DEFAULT_PARAMS.gait) -> float:
    """Nominal x of the last landing's sole point on a course of ``steps`` steps.

    Each step lands the swing sole D/2 in front of the support sole (Eq. 2; the right sole starts
    at x = 0). The paper's case measures 0.136 + 0.096 k m at step k, so this is an upper bound
    within a few cm.
    """
    return steps * gait.D_m / 2


def unreached_segments(terrain: Terrain, steps: int,
                       gait: GaitParams = DEFAULT_PARAMS.gait) -> list[tuple[float, float, int]]:
    """Segments no landing of a ``steps``-step course stands on: (x_start, angle, steps needed).

    ``steps needed`` lands about three steps on the segment.
    """
    reach = course_reach_m(steps, gait)
    return [(x, a, math.ceil(x / (gait.D_m / 2)) + 3) for x, a in terrain.segments if x > reach]
