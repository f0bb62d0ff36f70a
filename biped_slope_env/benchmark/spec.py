"""One episode of a benchmark: its terrain, its task conditions and its seed."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from ..terrain import Terrain

__all__ = ["EpisodeSpec", "with_course", "with_conditions"]


@dataclass(frozen=True)
class EpisodeSpec:
    terrain: Terrain
    conditions: dict = field(default_factory=dict)  # env kwargs with fixed values
    seed: int = 0
    label: str = ""
    cell: str = ""  # the stratum of a stratified suite (``stratified.cells``); "" otherwise


def with_course(spec: EpisodeSpec, steps: int) -> EpisodeSpec:
    """``spec`` walked for ``steps`` steps (the env's ``course_steps``), recorded in its
    conditions."""
    return dataclasses.replace(spec, conditions={**spec.conditions, "course_steps": int(steps)})


def with_conditions(spec: EpisodeSpec, conditions: dict) -> EpisodeSpec:
    """``spec`` with ``conditions`` fixed (they override the spec's own and its nuisances')."""
    return dataclasses.replace(spec, conditions={**spec.conditions, **conditions})
