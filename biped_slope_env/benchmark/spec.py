"""One episode of a benchmark: its terrain, its task conditions and its seed; and the physical
nuisances (``PERTURBATION``) that make episodes of the same ground independent draws.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..terrain import MIN_START_M, Terrain

__all__ = ["EpisodeSpec", "with_course", "with_conditions", "PERTURBATION", "perturbed",
           "variants"]

# physical nuisances drawn per episode (``perturbed``) or per variant (``variants``)
PERTURBATION = {
    "start_jitter_m": 0.02,  # every slope's start moves by up to this, either way [m]
    "angle_jitter_deg": 0.5,  # every non-flat segment's angle changes by up to this [deg]
    "friction": (0.8, 1.2),  # sliding friction, uniform in this range
}


@dataclass(frozen=True)
class EpisodeSpec:
    terrain: Terrain
    conditions: dict = field(default_factory=dict)  # env kwargs with fixed values
    seed: int = 0
    label: str = ""
    cell: str = ""  # the stratum of a stratified suite (``stratified.cells``); "" otherwise
    # the episode this one is a nuisance variant of (``variants``): its variants are scored
    # together, as one success probability; "" for an episode of its own
    group: str = ""


def with_course(spec: EpisodeSpec, steps: int) -> EpisodeSpec:
    """``spec`` walked for ``steps`` steps (the env's ``course_steps``), recorded in its
    conditions."""
    return dataclasses.replace(spec, conditions={**spec.conditions, "course_steps": int(steps)})


def with_conditions(spec: EpisodeSpec, conditions: dict) -> EpisodeSpec:
    """``spec`` with ``conditions`` fixed (they override the spec's own and its nuisances')."""
    return dataclasses.replace(spec, conditions={**spec.conditions, **conditions})


def perturbed(spec: EpisodeSpec, rng: np.random.Generator,
              redraw_friction: bool = False) -> EpisodeSpec:
    """``spec`` with one draw of ``PERTURBATION``: every slope's start and angle jittered, and
    the friction drawn, unless the spec fixes it (``redraw_friction`` draws it anyway)."""
    p = PERTURBATION
    segments, x_prev = [], MIN_START_M
    for x, a in spec.terrain.segments:
        x = max(x + rng.uniform(-p["start_jitter_m"], p["start_jitter_m"]), x_prev)
        a = a + rng.uniform(-p["angle_jitter_deg"], p["angle_jitter_deg"]) if a != 0.0 else 0.0
        segments.append((round(x, 4), round(a, 3)))
        x_prev = x + 0.01
    friction = {"friction": round(float(rng.uniform(*p["friction"])), 3)}
    cond = {**spec.conditions, **friction} if redraw_friction else \
        {**friction, **spec.conditions}
    return dataclasses.replace(spec, terrain=Terrain(segments), conditions=cond)


def variants(spec: EpisodeSpec, k: int, rng: np.random.Generator) -> list[EpisodeSpec]:
    """``k`` nuisance variants of ``spec``: each its own draw of ``PERTURBATION`` (the friction
    drawn anew) and its own seed, all in the group named by ``spec``'s seed. A policy's score on
    the group is the fraction of its variants walked: a success probability, not a coin flip."""
    if k < 1:
        raise ValueError(f"variants: k = {k}, must be >= 1")
    group = f"{spec.cell}#{spec.seed}"
    return [dataclasses.replace(perturbed(spec, rng, redraw_friction=True),
                                seed=int(rng.integers(0, 2**31 - 1)), group=group)
            for _ in range(k)]
