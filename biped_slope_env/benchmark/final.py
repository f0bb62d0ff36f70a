"""The final test suite, ``final``: walked once per final policy, in two parts.

- **In-distribution** (cells ``family|T band|payload band``, ``change``, ``patch``): the
  held-out design (``stratified.HELDOUT``: 20 episodes in every informative cell, 4 in the
  saturated ones, 150 change and 150 patch courses, each episode walked as two nuisance
  variants), drawn from seeds of its own (``FINAL_SEED``): fresh draws from the training ranges.
- **Beyond the training ranges** (cells ``ood:<kind>|T band``): grounds and conditions that no
  training draw reaches (``beyond_training`` says why, and a test holds every training draw to
  it), each kind at every gait-period band, the rest of the episode in-distribution:

  - ``steep_down``: one downhill of -20 to -16° (the training's steepest: -15°);
  - ``steep_up``: one uphill of 26-30° (25°);
  - ``heavy``: a 5.5-7.5 kg payload on flat, up (3-10°) or down (-3 to -10°) ground (5 kg at
    most);
  - ``between``: a 1.2-2.3 kg payload on the same grounds, the gap between the payload bands
    (0-1 and 2.5-5 kg);
  - ``slippery``: ground friction 0.5-0.7 on the same grounds (0.8-1.2; a patch's own apart);
  - ``segments``: 6 or 7 segments of ±3-8°, 0.15-0.22 m apart (5 at most);
  - ``sharp_ridge``: a ridge or valley of 11-15° each way (10° each way at most).

``final_suite(seed)`` builds the suite; another ``seed`` builds a twin of the same design, to
develop and time on without walking the suite itself.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..terrain import MIN_START_M, Terrain
from .spec import EpisodeSpec, perturbed
from .stratified import (
    COURSE_STEPS,
    FRICTION,
    PATCH_FRICTION,
    PAYLOAD_BANDS_KG,
    T_BANDS_S,
    heldout_suite,
)

__all__ = ["FINAL_SEED", "OOD_KINDS", "OOD", "TRAINING_LIMITS", "final_suite", "ood_suite",
           "ood_cells", "beyond_training"]

FINAL_SEED = 56_000
OOD_KINDS = ("steep_down", "steep_up", "heavy", "between", "slippery", "segments",
             "sharp_ridge")
# episodes per out-of-distribution cell (kind x T band), and the nuisance variants of each
OOD = {"per_cell": 16, "variants": 2}
# what the training draws reach (stratified: every family, change and patch course, either
# design): the bounds ``beyond_training`` tests against
TRAINING_LIMITS = {
    "angle_deg": (-15.0, 25.0),  # the steep family's extremes
    "payload_kg": tuple(PAYLOAD_BANDS_KG.values()),  # the bands (a pickup adds 2.5-5 kg)
    "friction": FRICTION,  # the ground's (a patch's own: PATCH_FRICTION)
    "segments": 5,  # the first design's change courses
    "ridge_deg": 10.0,  # the steepest either way of an up-down (or down-up) pair
}


def ood_cells() -> list[str]:
    return [f"ood:{k}|{t}" for k in OOD_KINDS for t in T_BANDS_S]


def _u(rng: np.random.Generator, lo: float, hi: float, nd: int = 3) -> float:
    return round(float(rng.uniform(lo, hi)), nd)


def _plain_ground(rng: np.random.Generator) -> Terrain:
    """Flat, an uphill (3-10°) or a downhill (-3 to -10°): ground the training walks often."""
    x0 = _u(rng, MIN_START_M, 0.5, 4)
    kind = int(rng.integers(3))
    if kind == 0:
        return Terrain([])
    return Terrain([(x0, _u(rng, 3.0, 10.0) * (1 if kind == 1 else -1))])


def _draw_ood(kind: str, t_band: str, rng: np.random.Generator) -> EpisodeSpec:
    x0 = _u(rng, MIN_START_M, 0.5, 4)
    payload, friction = _u(rng, *PAYLOAD_BANDS_KG["0-1kg"]), _u(rng, *FRICTION)
    if kind == "steep_down":
        terrain = Terrain([(x0, _u(rng, -20.0, -16.0))])
    elif kind == "steep_up":
        terrain = Terrain([(x0, _u(rng, 26.0, 30.0))])
    elif kind == "heavy":
        terrain, payload = _plain_ground(rng), _u(rng, 5.5, 7.5)
    elif kind == "between":
        terrain, payload = _plain_ground(rng), _u(rng, 1.2, 2.3)
    elif kind == "slippery":
        terrain, friction = _plain_ground(rng), _u(rng, *SLIPPERY_FRICTION)
    elif kind == "segments":
        segs, x = [], min(x0, 0.3)
        for _ in range(int(rng.integers(6, 8))):
            segs.append((round(x, 4), _u(rng, 3.0, 8.0) * (1 if rng.random() < 0.5 else -1)))
            x += _u(rng, 0.15, 0.22)
        terrain = Terrain(segs)
    elif kind == "sharp_ridge":
        a1, a2 = _u(rng, 11.0, 15.0), -_u(rng, 11.0, 15.0)
        if rng.random() < 0.5:  # a valley: down, then up
            a1, a2 = -a1, -a2
        terrain = Terrain([(x0, a1), (round(x0 + _u(rng, 0.3, 0.6), 4), a2)])
    else:
        raise ValueError(f"unknown kind {kind!r}: one of {', '.join(OOD_KINDS)}")
    cond = {"step_period_s": _u(rng, *T_BANDS_S[t_band]), "payload_kg": payload,
            "friction": friction, "course_steps": COURSE_STEPS}
    label = ",".join(f"{x:g}:{a:g}" for x, a in terrain.segments) or "flat"
    return EpisodeSpec(terrain, cond, int(rng.integers(0, 2**31 - 1)), label,
                       f"ood:{kind}|{t_band}")


SLIPPERY_FRICTION = (0.5, 0.7)


def _variants(spec: EpisodeSpec, k: int, rng: np.random.Generator) -> list[EpisodeSpec]:
    """``stratified``'s nuisance variants (``spec.variants``: the slopes jittered, the friction
    drawn anew, a seed each, one group), the friction of a ``slippery`` episode drawn anew
    within its own range, so that every variant stays beyond the training."""
    out, group = [], f"{spec.cell}#{spec.seed}"
    slippery = spec.cell.startswith("ood:slippery")
    for _ in range(k):
        v = perturbed(spec, rng, redraw_friction=True)
        if slippery:
            v = dataclasses.replace(v, conditions={**v.conditions,
                                                   "friction": _u(rng, *SLIPPERY_FRICTION)})
        out.append(dataclasses.replace(v, seed=int(rng.integers(0, 2**31 - 1)), group=group))
    return out


def ood_suite(seed: int = FINAL_SEED) -> list[EpisodeSpec]:
    """The part beyond the training ranges: ``OOD["per_cell"]`` episodes per kind x T band,
    each as its ``OOD["variants"]`` nuisance variants (variants of one episode together)."""
    rng = np.random.default_rng([seed, 10])
    rng_variants = np.random.default_rng([seed, 12])
    base = [_draw_ood(k, t, rng) for k in OOD_KINDS for t in T_BANDS_S
            for _ in range(OOD["per_cell"])]
    return [v for spec in base for v in _variants(spec, OOD["variants"], rng_variants)]


def final_suite(seed: int = FINAL_SEED) -> list[EpisodeSpec]:
    """Both parts: the in-distribution part (the held-out design from ``seed``), then the part
    beyond the training ranges."""
    return heldout_suite(seed) + ood_suite(seed)


def beyond_training(spec: EpisodeSpec) -> list[str]:
    """What of an episode lies beyond every training draw (``TRAINING_LIMITS``); [] if nothing.

    A nuisance variant's jitter (±0.5° on the angles, friction 0.8-1.2) stays inside."""
    lim, why = TRAINING_LIMITS, []
    angles = [a for _, a in spec.terrain.segments]
    lo, hi = lim["angle_deg"]
    if any(a < lo or a > hi for a in angles):
        why.append("angle")
    payload = spec.conditions.get("payload_kg", 0.0)
    if not any(b0 <= payload <= b1 for b0, b1 in lim["payload_kg"]):
        why.append("payload")
    f0, f1 = lim["friction"]
    if not f0 <= spec.conditions.get("friction", 1.0) <= f1:
        why.append("friction")
    if len(angles) > lim["segments"]:
        why.append("segments")
    r = lim["ridge_deg"]
    pairs = zip(angles, angles[1:], strict=False)
    if any((a > r and b < -r) or (a < -r and b > r) for a, b in pairs):
        why.append("ridge")
    return why


assert PATCH_FRICTION[1] < FRICTION[0]  # a patch's friction is its own condition, not the ground's
