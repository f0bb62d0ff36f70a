"""Slope profiles: a flat start, then ``(x_start_m, angle_deg)`` segments, height continuous.

``x`` is measured forward from the initial support ankle (which stands on the flat start at
x = 0); each segment runs from its ``x_start_m`` to the next one's, the last one to the end of
the course. Angles are inclinations in degrees, positive uphill.

This module is pure geometry: the plant turns ``Terrain.boxes()`` into MuJoCo geoms, and the
height and inclination queries are ground truth for ``info`` and scoring only. The controller
never imports it.

Named sets (``SLOPE_SETS``) are lists of terrains used by the benchmark; ``sample_terrain`` draws
the default training distribution.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Terrain",
    "MAX_SEGMENTS",
    "MIN_START_M",
    "MAX_ANGLE_DEG",
    "COURSE_END_M",
    "SLOPE_SETS",
    "RANDOM_SETS",
    "slope_set",
    "sample_terrain",
    "TRAIN_ANGLE_DEG",
    "parse_terrain",
]

MAX_SEGMENTS = 7  # segments after the flat start (the plant pre-allocates one box each)
MIN_START_M = 0.17  # a slope must start in front of the initial support toe (0.16 m)
MAX_ANGLE_DEG = 35.0  # steepest inclination accepted, up or down
COURSE_END_M = 30.0  # the last segment runs to here
FLAT_BEGIN_M = -3.0  # the flat start begins here (behind the robot)
TRAIN_ANGLE_DEG = (-15.0, 15.0)  # the default random terrains' angle range [deg]


@dataclass(frozen=True)
class Terrain:
    """A validated ground profile. Build with ``Terrain([(0.22, 7.18)])``."""

    segments: tuple[tuple[float, float], ...] = ()

    def __init__(self, segments: Iterable[Sequence[float]] = ()) -> None:
        object.__setattr__(self, "segments", _validate(segments))
        xs = [FLAT_BEGIN_M] + [s for s, _ in self.segments] + [COURSE_END_M]
        angles = [0.0] + [a for _, a in self.segments]
        heights = [0.0]
        for i, a in enumerate(angles):
            heights.append(heights[-1] + (xs[i + 1] - xs[i]) * math.tan(math.radians(a)))
        object.__setattr__(self, "_xs", np.array(xs))
        object.__setattr__(self, "_angles_deg", np.array(angles))
        object.__setattr__(self, "_heights", np.array(heights))
        # plain lists for the scalar queries (bisect on a list is faster than numpy here)
        object.__setattr__(self, "_xs_list", [float(x) for x in xs])
        object.__setattr__(self, "_h_list", [float(h) for h in heights])
        object.__setattr__(self, "_angles_list", [float(a) for a in angles])
        object.__setattr__(self, "_tans", [math.tan(math.radians(a)) for a in angles])

    # --- ground truth queries (scoring and info only) -----------------------------------------
    def _index(self, x: float) -> int:
        i = bisect.bisect_right(self._xs_list, x) - 1
        return min(max(i, 0), len(self._tans) - 1)

    def height(self, x: float) -> float:
        """Ground height [m] at horizontal position ``x`` [m]."""
        i = self._index(x)
        return self._h_list[i] + (x - self._xs_list[i]) * self._tans[i]

    def angle_deg(self, x: float) -> float:
        """Ground inclination [deg] at ``x`` [m] (the segment's angle; right-continuous)."""
        return self._angles_list[self._index(x)]

    def height_table(self) -> tuple[list[float], list[float], list[float]]:
        """(segment starts, heights there, slopes) behind ``height``: the flat start first, the
        course end last in the starts (one more start than slopes)."""
        return list(self._xs_list), list(self._h_list), list(self._tans)

    @property
    def breakpoints(self) -> np.ndarray:
        """x [m] of every segment start, the flat start's excluded."""
        return self._xs[1:-1].copy()

    def polyline(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, z) vertices of the surface from the flat start to the course end [m]."""
        return self._xs.copy(), self._heights.copy()

    def boxes(self, thickness_m: float = 0.1,
              splits: Sequence[float] = ()) -> list[tuple[float, float, float, float]]:
        """One box per segment, top face on the surface: (cx, cz, half_length, angle_rad).

        ``splits`` [m] cut a segment into collinear boxes there (the surface is unchanged), so
        that a stretch of ground can carry its own friction (``Plant.set_friction``'s patch).
        """
        cuts = {float(x) for x in splits if self._xs_list[0] < x < self._xs_list[-1]}
        # every box edge, with its height: breakpoints keep their own (exact) heights
        edges = sorted({**{x: h for x, h in zip(self._xs_list, self._h_list, strict=True)},
                        **{x: self.height(x) for x in cuts - set(self._xs_list)}}.items())
        out = []
        for (x0, z0), (x1, z1) in zip(edges[:-1], edges[1:], strict=False):
            a = math.radians(self._angles_list[self._index(x0)])
            half = 0.5 * math.hypot(x1 - x0, z1 - z0)
            nx, nz = -math.sin(a), math.cos(a)  # upward normal of the segment
            cx = 0.5 * (x0 + x1) - nx * thickness_m / 2
            cz = 0.5 * (z0 + z1) - nz * thickness_m / 2
            out.append((float(cx), float(cz), float(half), a))
        return out

    def __repr__(self) -> str:
        return f"Terrain({list(self.segments)!r})"


def _validate(segments: Iterable[Sequence[float]]) -> tuple[tuple[float, float], ...]:
    if isinstance(segments, Terrain):
        return segments.segments
    if isinstance(segments, (str, bytes)):
        raise ValueError(f"terrain must be a list of (x_start_m, angle_deg) pairs, got the string "
                         f"{segments!r} (on the command line, --terrain takes "
                         f"\"x_start:angle_deg,...\"; in Python, e.g. [(0.22, 7.18)])")
    try:
        items = list(segments)
    except TypeError:
        raise ValueError(
            f"terrain must be a list of (x_start_m, angle_deg) pairs, got {segments!r}"
        ) from None
    if len(items) > MAX_SEGMENTS:
        raise ValueError(f"terrain has {len(items)} segments: at most {MAX_SEGMENTS} are allowed")
    out: list[tuple[float, float]] = []
    for k, seg in enumerate(items):
        try:
            x, a = seg
            x, a = float(x), float(a)
        except (TypeError, ValueError):
            raise ValueError(
                f"terrain segment {k} = {seg!r}: must be a pair of numbers (x_start_m, angle_deg)"
            ) from None
        if not (math.isfinite(x) and math.isfinite(a)):
            raise ValueError(f"terrain segment {k} = {seg!r}: values must be finite")
        if abs(a) > MAX_ANGLE_DEG:
            raise ValueError(
                f"terrain segment {k}: angle {a} deg is beyond the supported range "
                f"[-{MAX_ANGLE_DEG}, {MAX_ANGLE_DEG}] deg"
            )
        if x < MIN_START_M:
            raise ValueError(
                f"terrain segment {k}: x_start {x} m is behind the robot's initial support toe; "
                f"slopes must start at x >= {MIN_START_M} m"
            )
        if x >= COURSE_END_M:
            raise ValueError(
                f"terrain segment {k}: x_start {x} m is beyond the course end {COURSE_END_M} m"
            )
        if out and x <= out[-1][0]:
            raise ValueError(
                f"terrain segment {k}: x_start {x} m must be greater than the previous one "
                f"({out[-1][0]} m): starts must be strictly increasing"
            )
        out.append((x, a))
    return tuple(out)


def parse_terrain(text: str) -> Terrain:
    """Parse ``"0.3:9.5,1.1:-4"`` (``x_start:angle_deg`` pairs) into a Terrain."""
    text = text.strip()
    if text in ("", "flat"):
        return Terrain([])
    segs = []
    for part in text.split(","):
        try:
            x, a = part.split(":")
            segs.append((float(x), float(a)))
        except ValueError:
            raise ValueError(
                f"bad terrain segment {part!r} in {text!r}: expected x_start_m:angle_deg, "
                "e.g. '0.3:9.5,1.1:-4'"
            ) from None
    return Terrain(segs)


def sample_terrain(
    rng: np.random.Generator,
    n_segments: tuple[int, int] = (1, 2),
    angle_deg: tuple[float, float] = TRAIN_ANGLE_DEG,
    start_m: tuple[float, float] = (0.17, 0.6),
    spacing_m: tuple[float, float] = (0.4, 1.0),
) -> Terrain:
    """The default training distribution: 1-2 segments, angles in ``TRAIN_ANGLE_DEG`` (±15°),
    first start 0.17-0.6 m."""
    n = int(rng.integers(n_segments[0], n_segments[1] + 1))
    x = float(rng.uniform(*start_m))
    segs = []
    for _ in range(n):
        segs.append((round(x, 4), round(float(rng.uniform(*angle_deg)), 3)))
        x += float(rng.uniform(*spacing_m))
    return Terrain(segs)


def _single(angles: Sequence[float], start: float = 0.22) -> list[Terrain]:
    return [Terrain([(start, a)]) for a in angles]


SLOPE_SETS: dict[str, list[Terrain]] = {
    "flat": [Terrain([])],
    "paper": [Terrain([(0.22, 7.18)])],
    "uphill": _single([3.0, 5.0, 7.18, 10.0, 15.0, 20.0]),
    "downhill": _single([-3.0, -5.0, -7.18, -10.0]),
    "mixed": [
        Terrain([(0.22, 7.0), (0.8, -5.0)]),
        Terrain([(0.22, -5.0), (0.8, 7.0)]),
        Terrain([(0.3, 10.0), (0.9, 0.0), (1.3, -6.0)]),
        Terrain([(0.25, -8.0), (0.75, 4.0)]),
    ],
    "steep": _single([20.0, 25.0, 30.0, -12.0, -15.0]),
}


# seeded draws from the training distribution, held out from training (which draws from the
# env's own generator): "val" for model selection during training, "test" for the benchmark
RANDOM_SETS = {"train": 12345, "val": 777, "test": 2024}


def slope_set(name: str, n_random: int = 8, seed: int | None = None,
              angle_deg: tuple[float, float] = TRAIN_ANGLE_DEG) -> list[Terrain]:
    """A named set of terrains; ``train``, ``val`` and ``test`` draw ``n_random`` terrains from
    the random distribution (angles in ``angle_deg``) with their own fixed seeds."""
    if name in RANDOM_SETS:
        rng = np.random.default_rng(RANDOM_SETS[name] if seed is None else seed)
        return [sample_terrain(rng, angle_deg=angle_deg) for _ in range(n_random)]
    if name not in SLOPE_SETS:
        allowed = ", ".join(sorted([*SLOPE_SETS, *RANDOM_SETS]))
        raise ValueError(f"unknown slope set {name!r}: choose one of {allowed}")
    return list(SLOPE_SETS[name])
