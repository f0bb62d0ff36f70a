"""Stratified suites: distinct draws of the conditions crossed with the ground, in roles.

- **cells**: terrain family (``FAMILIES``) × gait-period band (``T_BANDS_S``) × payload band
  (``PAYLOAD_BANDS_KG``), 7 × 3 × 2 = 42 cells. Each episode draws its terrain from the
  family's ranges, its T and payload uniformly within the cell's bands and its friction from
  ``FRICTION``: no two episodes share a draw, so fast gaits and payloads meet every ground.
- **change courses** (cell ``change``): the ground changes five times in 1.4 m (up, flat,
  down, then a ridge) and a 2.5-5 kg payload is picked up in the plant at a random step. No
  gains fixed for the episode can be right before and after.
- **friction-patch courses** (cell ``patch``): the same changing ground with a slippery
  stretch (``PATCH_FRICTION``, 0.3-0.6 m long, from 0.3-0.7 m), a ground box of its own in the
  plant, instead of the load; drawn from their own random stream.

Every course is ``COURSE_STEPS`` steps long (about 1.4 m). Each role is generated from its own
seed (``ROLE_SEEDS``), so the suites never depend on anything a run does:

- ``train``: what searches draw, a fresh draw per generation (``generation``); learners sample
  the same cells from the env's own generator (``suite_env.StratifiedTrainEnv``,
  ``draw_episode``);
- ``val``: fixed; model selection and nothing else (success rate first, return second), the
  same episodes for every training seed;
- ``val_changing``: fixed, 48 change and 48 patch courses, for selection where the conditions
  change mid-course (``val`` has 24 such courses);
- ``dev``: drawn like ``val``, 5 episodes per cell and 30 of each changing course, a
  development suite: policies have been compared on it again and again;
- ``dev2``: a development suite of the held-out design (``HELDOUT``; ``heldout_suite``),
  walked once by each policy of 2026-12-23 and 24 as the held-out suite and a development suite
  since; the final suite (``final.py``) has its design from seeds of its own. The design is
  built to resolve differences: 20 episodes in every cell where some policy
  fails, 4 in the cells where every policy walked every ``dev`` episode (``SATURATED``), 150
  change and 150 patch courses of the second design, and every episode walked as ``variants``
  nuisance variants (``spec.variants``: the slopes' starts and angles jittered, the friction
  drawn anew), scored together as one success probability.
"""

from __future__ import annotations

import numpy as np

from ..terrain import MIN_START_M, Terrain
from .spec import EpisodeSpec, variants

__all__ = ["FAMILIES", "T_BANDS_S", "PAYLOAD_BANDS_KG", "FRICTION", "ROLE_SEEDS", "COURSE_STEPS",
           "CHANGE", "PATCH", "PATCH_FRICTION", "CHANGE_MIX", "DESIGNS", "cells",
           "stratified_suite", "cell_of", "draw_episode", "band_weights", "HELDOUT", "SATURATED",
           "heldout_suite", "draw_cell", "SELECT", "select_suite", "select_power"]

FAMILIES = ("flat", "up", "down", "ridge", "valley", "multi", "steep")
T_BANDS_S = {"T1.0-1.6": (1.0, 1.6), "T1.6-2.3": (1.6, 2.3), "T2.3-3.0": (2.3, 3.0)}
PAYLOAD_BANDS_KG = {"0-1kg": (0.0, 1.0), "2.5-5kg": (2.5, 5.0)}
FRICTION = (0.8, 1.2)
COURSE_STEPS = 14
CHANGE = "change"  # the cell of the within-episode-change courses
PATCH = "patch"  # the cell of the friction-patch courses
PATCH_FRICTION = (0.1, 0.3)  # the patch's friction coefficient: from holding to sliding
# how the changing courses are built: 1, up, flat, down, then a ridge, the load picked up at
# steps 3-8 (val, val_changing, dev); 2, up, flat, down, then flat to the end, the load picked up
# at steps 2-6 and the patch on the slopes, so that the change meets ground whose walking the
# gains decide and no course ends on ground no gains walk
DESIGNS = (1, 2)
# the odds searches and learners draw the changing courses with: a patch 15% of the draws, a
# change course a quarter of the rest (36% changing in all)
CHANGE_MIX = (0.25, 0.15)
ROLE_SEEDS = {"train": 51_000, "val": 52_000, "val_changing": 52_100, "dev": 53_000,
              "dev2": 54_000, "select": 57_000}
# the selection suite (``select_suite``): weighted to where training seeds differ, the fast gaits
# and slow loaded steep, multi-segment and ridged ground; every episode as two variants
SELECT = {"fast_band": "T1.0-1.6", "per_fast_cell": 8,
          "slow_loaded": ("steep|T2.3-3.0|2.5-5kg", "multi|T2.3-3.0|2.5-5kg",
                          "ridge|T2.3-3.0|2.5-5kg"),
          "per_slow_loaded_cell": 8, "per_other_cell": 2, "change": 24, "patch": 24,
          "design": 2, "variants": 2}
# episodes per cell, change courses and patch courses per role
# (dev: 42 x 5 + 30 + 30 = 270 distinct episodes)
DEFAULT_SIZES = {"train": (1, 6, 0), "val": (3, 12, 12), "val_changing": (0, 48, 48),
                 "dev": (5, 30, 30)}
# the cells where every policy recorded on dev (23 of them: the hand-tuned gains, the
# contenders and every learned seed) walked all five episodes
SATURATED = ("flat|T1.6-2.3|0-1kg", "flat|T1.6-2.3|2.5-5kg", "flat|T2.3-3.0|0-1kg",
             "flat|T2.3-3.0|2.5-5kg", "up|T2.3-3.0|0-1kg", "down|T2.3-3.0|0-1kg",
             "valley|T2.3-3.0|2.5-5kg")
# the held-out suite: episodes per cell (SATURATED ones apart), per saturated cell, change and
# patch courses, their design, and the nuisance variants each episode is walked as
HELDOUT = {"per_cell": 20, "per_saturated_cell": 4, "change": 150, "patch": 150, "design": 2,
           "variants": 2}


def cells() -> list[str]:
    """Every cell's name, ``family|T band|payload band``, then ``change`` and ``patch``."""
    return [f"{f}|{t}|{p}" for f in FAMILIES for t in T_BANDS_S for p in PAYLOAD_BANDS_KG] + \
        [CHANGE, PATCH]


def cell_of(record: dict) -> str:
    """The cell of an episode record (its ``cell``; ``""`` for the named sets)."""
    return record.get("cell", "")


def _u(rng: np.random.Generator, lo: float, hi: float, nd: int = 3) -> float:
    return round(float(rng.uniform(lo, hi)), nd)


def _family_terrain(family: str, rng: np.random.Generator) -> Terrain:
    """One ground of a family (angles in degrees, starts in metres, all within the course)."""
    x0 = _u(rng, MIN_START_M, 0.5, 4)
    if family == "flat":
        return Terrain([])
    if family == "up":
        return Terrain([(x0, _u(rng, 3.0, 15.0))])
    if family == "down":
        return Terrain([(x0, _u(rng, -12.0, -3.0))])
    if family == "steep":  # beyond the training range's comfort: steep up, or steep down
        a = _u(rng, 15.0, 25.0) if rng.random() < 0.5 else _u(rng, -15.0, -12.0)
        return Terrain([(x0, a)])
    if family in ("ridge", "valley"):
        a1, a2 = _u(rng, 3.0, 10.0), _u(rng, -10.0, -3.0)
        if family == "valley":  # down, then up
            a1, a2 = -a1, -a2
        return Terrain([(x0, a1), (round(x0 + _u(rng, 0.3, 0.6), 4), a2)])
    if family == "multi":  # three segments of either sign, 0.3-0.45 m apart
        segs, x = [], min(x0, 0.35)
        for _ in range(3):
            a = _u(rng, 3.0, 10.0) * (1 if rng.random() < 0.5 else -1)
            segs.append((round(x, 4), a))
            x += _u(rng, 0.3, 0.45)
        return Terrain(segs)
    raise ValueError(f"unknown terrain family {family!r}: one of {', '.join(FAMILIES)}")


def _change_terrain(rng: np.random.Generator) -> Terrain:
    """Up, flat, down, then a ridge (up, down): five changes of the ground in 1.4 m."""
    x = _u(rng, MIN_START_M, 0.25, 4)
    segs = []
    for a in (_u(rng, 3.0, 8.0), 0.0, _u(rng, -8.0, -3.0), _u(rng, 3.0, 8.0),
              _u(rng, -8.0, -3.0)):
        segs.append((round(x, 4), a))
        x += _u(rng, 0.2, 0.3)
    return Terrain(segs)


def stratified_suite(role: str, per_cell: int | None = None, change: int | None = None,
                     generation: int = 0, patch: int | None = None) -> list[EpisodeSpec]:
    """The episodes of a role: ``per_cell`` per cell, ``change`` change courses and ``patch``
    friction-patch courses (those last from a random stream of their own).

    Defaults: ``DEFAULT_SIZES``. ``generation`` gives ``train`` a fresh draw (searches use one
    per generation); the other roles accept only 0. ``dev2`` is ``heldout_suite()`` and
    takes no sizes.
    """
    if role not in ROLE_SEEDS:
        raise ValueError(f"unknown role {role!r}: one of {', '.join(ROLE_SEEDS)}")
    if role == "select":
        if (per_cell, change, patch, generation) != (None, None, None, 0):
            raise ValueError("role 'select' is fixed (SELECT): it takes no sizes or generation")
        return select_suite()
    if role == "dev2":
        if (per_cell, change, patch, generation) != (None, None, None, 0):
            raise ValueError("role 'dev2' is fixed (HELDOUT): it takes no sizes or generation")
        return heldout_suite()
    if generation and role != "train":
        raise ValueError(f"role {role!r} is fixed: only 'train' draws anew per generation")
    n_cell, n_change, n_patch = DEFAULT_SIZES[role]
    n_cell = n_cell if per_cell is None else per_cell
    n_change = n_change if change is None else change
    n_patch = n_patch if patch is None else patch
    if min(n_cell, n_change, n_patch) < 0 or n_cell + n_change + n_patch == 0:
        raise ValueError(f"per_cell = {per_cell}, change = {change}, patch = {patch}: "
                         "need some episodes, none negative")
    rng = np.random.default_rng([ROLE_SEEDS[role], generation])
    rng_patch = np.random.default_rng([ROLE_SEEDS[role], generation, 1])
    grid = [c for c in cells() if c not in (CHANGE, PATCH)]
    return [draw_cell(c, rng) for c in grid for _ in range(n_cell)] + \
        [draw_cell(CHANGE, rng) for _ in range(n_change)] + \
        [draw_cell(PATCH, rng_patch) for _ in range(n_patch)]


def heldout_suite(seed: int = ROLE_SEEDS["dev2"]) -> list[EpisodeSpec]:
    """The held-out suite (``HELDOUT``), every episode as its nuisance variants, in the order
    cells, change courses, patch courses (variants of one episode together).

    ``seed`` builds a suite of the same design from other seeds: a twin to time or test on
    without walking the held-out episodes themselves.
    """
    h = HELDOUT
    rng = np.random.default_rng([seed, 0])
    rng_variants = np.random.default_rng([seed, 2])
    grid = [c for c in cells() if c not in (CHANGE, PATCH)]
    base = [draw_cell(c, rng) for c in grid
            for _ in range(h["per_saturated_cell"] if c in SATURATED else h["per_cell"])]
    base += [draw_cell(CHANGE, rng, h["design"]) for _ in range(h["change"])]
    base += [draw_cell(PATCH, rng, h["design"]) for _ in range(h["patch"])]
    return [v for spec in base for v in variants(spec, h["variants"], rng_variants)]


def select_suite(seed: int = ROLE_SEEDS["select"]) -> list[EpisodeSpec]:
    """The selection suite (``SELECT``), every episode as its nuisance variants: 8 episodes in
    each fast-gait cell and in each slow loaded steep, multi and ridge cell, 2 elsewhere, 24
    change and 24 patch courses of the second design; never a test suite's episodes."""
    s = SELECT
    rng = np.random.default_rng([seed, 0])
    rng_variants = np.random.default_rng([seed, 2])
    grid = [c for c in cells() if c not in (CHANGE, PATCH)]

    def n(c: str) -> int:
        if c.split("|")[1] == s["fast_band"]:
            return s["per_fast_cell"]
        return s["per_slow_loaded_cell"] if c in s["slow_loaded"] else s["per_other_cell"]

    base = [draw_cell(c, rng) for c in grid for _ in range(n(c))]
    base += [draw_cell(CHANGE, rng, s["design"]) for _ in range(s["change"])]
    base += [draw_cell(PATCH, rng, s["design"]) for _ in range(s["patch"])]
    return [v for spec in base for v in variants(spec, s["variants"], rng_variants)]


def select_power(drop: float = 0.1, discordance: float = 0.2, alpha: float = 0.05,
                 variant_correlation: float = 0.5) -> dict[str, float]:
    """The power of a one-sided paired comparison of two checkpoints on the selection suite, per
    part, against a true ``drop`` in success: each episode a unit (its variants' mean), a
    ``discordance`` of the walks differing between the two, the variants of one episode
    correlated by ``variant_correlation``."""
    import math

    from scipy import stats as st

    k = SELECT["variants"]
    sd = math.sqrt(discordance * (1 + (k - 1) * variant_correlation) / k)
    fast = SELECT["per_fast_cell"] * sum(1 for c in cells() if SELECT["fast_band"] in c)
    parts = {"fast gaits (T 1.0-1.6 s)": fast,
             "slow loaded steep, multi, ridge": SELECT["per_slow_loaded_cell"] *
             len(SELECT["slow_loaded"]),
             "changing courses": SELECT["change"] + SELECT["patch"]}
    z = st.norm.ppf(1 - alpha)
    return {name: float(st.norm.cdf(drop * math.sqrt(n) / sd - z)) for name, n in parts.items()}


def draw_episode(rng: np.random.Generator, change_fraction: float = 0.125,
                 patch_fraction: float = 0.0,
                 t_band_weights: tuple[float, ...] | None = None,
                 design: int = 1) -> EpisodeSpec:
    """One episode of a random cell, drawn as the suites draw theirs: what learners sample
    (``suite_env.StratifiedTrainEnv``). ``change_fraction`` of them are change courses and
    ``patch_fraction`` friction-patch courses (0, the default, draws no number for them).

    ``t_band_weights`` (one weight per ``T_BANDS_S`` band, in its order) draws the static
    cells' gait-period band with those odds, then the family and payload band uniformly; None
    (the default) draws the 42 cells uniformly. ``design`` builds the changing courses
    (``DESIGNS``).
    """
    if design not in DESIGNS:
        raise ValueError(f"design = {design!r}: one of {DESIGNS}")
    if patch_fraction > 0 and rng.random() < patch_fraction:
        return draw_cell(PATCH, rng, design)
    if rng.random() < change_fraction:
        return draw_cell(CHANGE, rng, design)
    grid = [c for c in cells() if c not in (CHANGE, PATCH)]
    if t_band_weights is None:
        return draw_cell(grid[int(rng.integers(len(grid)))], rng)
    w = band_weights(t_band_weights)
    band = list(T_BANDS_S)[int(rng.choice(len(w), p=w))]
    in_band = [c for c in grid if c.split("|")[1] == band]
    return draw_cell(in_band[int(rng.integers(len(in_band)))], rng)


def band_weights(weights) -> np.ndarray:
    """``weights`` over ``T_BANDS_S`` normalised to odds (``ValueError``, one line, if there
    is not one non-negative finite weight per band or they sum to zero)."""
    w = np.asarray(weights, dtype=float)
    if w.shape != (len(T_BANDS_S),) or not np.all(np.isfinite(w)) or np.any(w < 0) \
            or w.sum() <= 0:
        raise ValueError(f"t_band_weights = {weights!r}: need {len(T_BANDS_S)} non-negative "
                         f"weights (bands {', '.join(T_BANDS_S)}), not all zero")
    return w / w.sum()


def _change_terrain_2(rng: np.random.Generator) -> Terrain:
    """Up, flat, down, then flat to the end: three changes of the ground in the first metre."""
    x = _u(rng, MIN_START_M, 0.3, 4)
    up, top, down = _u(rng, 0.25, 0.4), _u(rng, 0.15, 0.3), _u(rng, 0.25, 0.4)
    return Terrain([(x, _u(rng, 3.0, 10.0)), (round(x + up, 4), 0.0),
                    (round(x + up + top, 4), _u(rng, -10.0, -3.0)),
                    (round(x + up + top + down, 4), 0.0)])


def draw_cell(cell: str, rng: np.random.Generator, design: int = 1) -> EpisodeSpec:
    """One episode of ``cell`` (a grid cell, ``CHANGE`` or ``PATCH``; ``design`` for the
    changing courses), drawn from ``rng``."""
    if cell == CHANGE and design == 2:
        cond = _conditions(rng, (1.0, 3.0), (0.0, 1.0))
        cond |= {"payload_add_kg": _u(rng, 2.5, 5.0),
                 "payload_add_step": float(rng.integers(2, 7))}
        return _spec(_change_terrain_2(rng), cond, rng, CHANGE)
    if cell == PATCH and design == 2:
        cond = _conditions(rng, (1.0, 3.0), (0.0, 1.0))
        terrain = _change_terrain_2(rng)
        x0 = _u(rng, terrain.segments[0][0], terrain.segments[2][0])  # from the up slope on
        cond |= {"patch_friction": _u(rng, *PATCH_FRICTION), "patch_start_m": x0,
                 "patch_length_m": _u(rng, 0.3, 0.6)}
        return _spec(terrain, cond, rng, PATCH)
    if cell == CHANGE:
        cond = _conditions(rng, (1.0, 3.0), (0.0, 1.0))
        cond |= {"payload_add_kg": _u(rng, 2.5, 5.0),
                 "payload_add_step": float(rng.integers(3, 9))}
        return _spec(_change_terrain(rng), cond, rng, CHANGE)
    if cell == PATCH:
        x0 = _u(rng, 0.3, 0.7)
        cond = _conditions(rng, (1.0, 3.0), (0.0, 1.0))
        cond |= {"patch_friction": _u(rng, *PATCH_FRICTION), "patch_start_m": x0,
                 "patch_length_m": _u(rng, 0.3, 0.6)}
        return _spec(_change_terrain(rng), cond, rng, PATCH)
    family, t_name, p_name = cell.split("|")
    cond = _conditions(rng, T_BANDS_S[t_name], PAYLOAD_BANDS_KG[p_name])
    return _spec(_family_terrain(family, rng), cond, rng, cell)


def _conditions(rng: np.random.Generator, t_s: tuple, payload_kg: tuple) -> dict:
    """An episode's T, payload and friction, drawn in that order, on a COURSE_STEPS course."""
    return {"step_period_s": _u(rng, *t_s), "payload_kg": _u(rng, *payload_kg),
            "friction": _u(rng, *FRICTION), "course_steps": COURSE_STEPS}


def _spec(terrain: Terrain, cond: dict, rng: np.random.Generator, cell: str) -> EpisodeSpec:
    label = ",".join(f"{x:g}:{a:g}" for x, a in terrain.segments) or "flat"
    return EpisodeSpec(terrain, cond, int(rng.integers(0, 2**31 - 1)), label, cell)
