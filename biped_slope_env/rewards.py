"""The reward of ``BipedSlope-v0``: named terms, each reported in ``info``, summed.

Weights are per term (``DEFAULT_REWARD_WEIGHTS``, overridden per env by ``reward_weights``).
The benchmark scores success, not this reward: the reward is what a learner is taught with.
"""

from __future__ import annotations

import math

__all__ = ["REWARD_TERMS", "DEFAULT_REWARD_WEIGHTS", "reward_weights", "reward_terms"]

REWARD_TERMS = ("progress", "alive", "torso", "cog", "energy", "action_rate", "fall", "success",
                "stall")
DEFAULT_REWARD_WEIGHTS = {
    "progress": 100.0,  # per metre the hip advances along x
    "alive": 0.05,  # per decision not fallen
    "torso": 2.0,  # × (true torso pitch [rad])², per decision
    "cog": 0.02,  # × |COG error| / 1 cm, per decision (the controller's own error; linear so
    #              that a large error on a steep slope does not swamp every other term)
    "energy": 0.01,  # per joule of positive and negative mechanical work Σ|τ q̇| dt
    "action_rate": 0.05,  # × |a - a_prev|²
    "fall": 20.0,  # once, on a fall
    "success": 0.0,  # once, when the course is completed
    "stall": 0.0,  # once, when the time limit ends the episode (a stall is a failure too)
}


def reward_weights(overrides: dict | None) -> dict[str, float]:
    """The default weights with ``overrides`` applied (``ValueError`` for a bad one)."""
    out = dict(DEFAULT_REWARD_WEIGHTS)
    for k, v in (overrides or {}).items():
        if k not in DEFAULT_REWARD_WEIGHTS:
            raise ValueError(f"reward_weights: unknown term {k!r}; terms are {REWARD_TERMS}")
        if not (isinstance(v, (int, float)) and math.isfinite(v)):
            raise ValueError(f"reward_weights[{k!r}] = {v!r}: must be a finite number")
        out[k] = float(v)
    return out


def reward_terms(w: dict[str, float], *, advance_m: float, fallen: bool, torso_sq: float,
                 cog_m: float, energy_j: float, action_change_sq: float, done: bool,
                 stalled: bool) -> dict[str, float]:
    """Each term of one decision's reward (their sum is the reward)."""
    return {
        "progress": w["progress"] * advance_m,
        "alive": w["alive"] * (not fallen),
        "torso": -w["torso"] * torso_sq,
        "cog": -w["cog"] * cog_m / 0.01,
        "energy": -w["energy"] * energy_j,
        "action_rate": -w["action_rate"] * action_change_sq,
        "fall": -w["fall"] * fallen,
        "success": w["success"] * done,
        "stall": -w["stall"] * stalled,
    }
