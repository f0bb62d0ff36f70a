"""Task conditions of ``BipedSlope-v0``: their ranges, their draws, and the mid-course events.

A condition is a number or a ``(low, high)`` range drawn uniformly per episode, within the
allowed range of ``CONDITIONS``. Some act on the plant only (the payload, the friction and a
friction patch: the controller is not told), some on the controller's model of the robot
(``model_mass_scale``, ``dob_inertia_scale``) or its sensors (noise), and one sets the gait
(``step_period_s``). Two are events within an episode: a load picked up once a number of steps
have landed (``payload_add_kg`` at ``payload_add_step``), and a stretch of ground of another
friction (``patch_*``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["CONDITIONS", "CONDITION_LIST", "Condition", "DRAW_ORDER", "conditions_table",
           "check_condition", "parse_range", "ConditionRanges", "friction_patch",
           "PayloadPickup"]

@dataclass(frozen=True)
class Condition:
    """One task condition: a number or a (low, high) range, drawn per episode."""

    name: str  # its argument's name, with its unit
    low: float  # the allowed range
    high: float
    default: float  # the paper's setting
    doc: str  # what it is, for the env's argument table


# every condition, declared once, in the order the env draws them (part of what a seed means:
# do not reorder); the env's arguments, checks, draws and docstring table come from this list
CONDITION_LIST = (
    Condition("step_period_s", 0.8, 5.0, 3.0, "T [s], the gait period"),
    Condition("payload_kg", 0.0, 10.0, 0.0, "torso payload [kg] (plant only)"),
    Condition("friction", 0.2, 2.0, 1.0, "ground friction"),
    Condition("model_mass_scale", 0.5, 1.5, 1.0, "controller's link masses / plant's"),
    Condition("encoder_noise_rad", 0.0, 0.01, 0.0, "encoder noise std [rad]"),
    Condition("touch_noise_n", 0.0, 20.0, 0.0, "touch-force noise std [N]"),
    Condition("dob_inertia_scale", 0.25, 2.0, 1.0, "DOB nominal inertia mismatch"),
    Condition("payload_add_kg", 0.0, 10.0, 0.0,
              "payload [kg] added mid-course in the plant (a load picked up), at payload_add_step"),
    Condition("payload_add_step", 0.0, 100.0, 0.0,
              "the steps landed when payload_add_kg is added (0: never); rounded"),
    Condition("patch_friction", 0.0, 2.0, 0.0,
              "friction of a stretch of ground, in the plant (0: no patch)"),
    Condition("patch_start_m", 0.0, 30.0, 0.0, "where that patch begins [m] (x >= 0.17 m)"),
    Condition("patch_length_m", 0.0, 5.0, 0.0, "that patch's horizontal length [m] (0: no patch)"),
)
# name -> (allowed low, allowed high, the paper's default)
CONDITIONS = {c.name: (c.low, c.high, c.default) for c in CONDITION_LIST}
DRAW_ORDER = tuple(c.name for c in CONDITION_LIST)


def conditions_table() -> str:
    """The conditions' rows of the env's argument table (its docstring)."""
    return "\n".join(f"    | {c.name} | {c.default:g} | {c.doc}; within [{c.low:g}, {c.high:g}] |"
                     for c in CONDITION_LIST)


def parse_range(name: str, value, lo: float, hi: float) -> tuple[float, float]:
    """A number or a (low, high) range within [lo, hi], as a pair (``ValueError`` if not)."""
    if isinstance(value, (int, float)):
        pair = (float(value), float(value))
    else:
        try:
            pair = tuple(float(v) for v in value)
        except (TypeError, ValueError):
            pair = ()
        if len(pair) != 2:
            raise ValueError(f"{name} = {value!r}: give a number or a (low, high) range")
        if pair[0] > pair[1]:
            raise ValueError(f"{name} = {value!r}: the range is reversed (low {pair[0]:g} > "
                             f"high {pair[1]:g}); give it as ({pair[1]:g}, {pair[0]:g})")
    if not all(math.isfinite(v) and lo <= v <= hi for v in pair):
        raise ValueError(f"{name} = {value!r}: must lie within [{lo}, {hi}]")
    return pair


def check_condition(name: str, value) -> float:
    """A task condition fixed to one number, checked as ``make`` checks it (``ValueError``)."""
    if name not in CONDITIONS:
        raise ValueError(f"unknown condition {name!r}: one of {', '.join(CONDITIONS)}")
    return parse_range(name, value, *CONDITIONS[name][:2])[0]


class ConditionRanges:
    """Every condition's range for one env, checked; ``draw`` gives one episode's values."""

    def __init__(self, **values) -> None:
        self.ranges = {name: parse_range(name, values.get(name, CONDITIONS[name][2]),
                                         *CONDITIONS[name][:2]) for name in DRAW_ORDER}

    def draw(self, rng: np.random.Generator, fixed: dict | None = None) -> dict[str, float]:
        """One episode's conditions: each drawn from its range (a fixed value draws nothing),
        then ``fixed`` (checked) overriding them; the pickup step is a whole number."""
        out = {name: lo if lo == hi else float(rng.uniform(lo, hi))
               for name, (lo, hi) in self.ranges.items()}
        for name, value in (fixed or {}).items():
            out[name] = check_condition(name, value)
        out["payload_add_step"] = float(round(out["payload_add_step"]))
        return out


def friction_patch(cond: dict) -> tuple[float, float, float] | None:
    """(start [m], end [m], friction) of an episode's patch, or None without one."""
    if cond["patch_friction"] > 0 and cond["patch_length_m"] > 0:
        x0 = cond["patch_start_m"]
        return (x0, x0 + cond["patch_length_m"], cond["patch_friction"])
    return None


class PayloadPickup:
    """A load picked up mid-course: once ``at_step`` steps have landed the plant's payload
    grows by ``add_kg`` (in the plant only: the controller is not told)."""

    def __init__(self, cond: dict) -> None:
        self.base_kg, self.add_kg = cond["payload_kg"], cond["payload_add_kg"]
        self.at_step = cond["payload_add_step"]
        self.done = not (self.add_kg > 0 and self.at_step >= 1)

    def update(self, plant, steps_landed: int) -> None:
        if not self.done and steps_landed >= self.at_step:
            plant.set_payload(self.base_kg + self.add_kg)
            self.done = True

    @property
    def happened(self) -> bool:
        return self.done and self.add_kg > 0 and self.at_step >= 1
