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

import numpy as np

__all__ = ["CONDITIONS", "check_condition", "parse_range", "ConditionRanges", "friction_patch",
           "PayloadPickup"]

# name -> (allowed low, allowed high, the paper's default)
CONDITIONS = {
    "step_period_s": (0.8, 5.0, 3.0),
    "payload_kg": (0.0, 10.0, 0.0),
    "payload_add_kg": (0.0, 10.0, 0.0),  # added to the plant's payload mid-course ...
    "payload_add_step": (0.0, 100.0, 0.0),  # ... once this many steps have landed (0: never)
    "friction": (0.2, 2.0, 1.0),
    "patch_friction": (0.0, 2.0, 0.0),  # a stretch of ground with this friction (0: none) ...
    "patch_start_m": (0.0, 30.0, 0.0),  # ... from here (>= terrain.MIN_START_M) ...
    "patch_length_m": (0.0, 5.0, 0.0),  # ... this long, horizontally (0: none)
    "model_mass_scale": (0.5, 1.5, 1.0),
    "encoder_noise_rad": (0.0, 0.01, 0.0),
    "touch_noise_n": (0.0, 20.0, 0.0),
    "dob_inertia_scale": (0.25, 2.0, 1.0),
}
# the order the env draws them in (part of what a seed means: do not reorder)
DRAW_ORDER = ("step_period_s", "payload_kg", "friction", "model_mass_scale", "encoder_noise_rad",
              "touch_noise_n", "dob_inertia_scale", "payload_add_kg", "payload_add_step",
              "patch_friction", "patch_start_m", "patch_length_m")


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
