"""The paper's walking controller. Imports neither MuJoCo nor the terrain module.

``walker.Walker`` is the controller: encoders, touch sensors and time in, joint torques out.
Its arithmetic runs compiled (numba), one call per control tick; the first use on a machine
compiles it, and every later process loads it from numba's cache.
"""

from __future__ import annotations

import os
import pathlib
import sys

__all__ = ["compiled_on_disk", "compile_notice", "COMPILE_NOTE", "COMPILE_S"]

# the first compile on a fresh cache, on the 2-core machines measured (docs/performance.md,
# "Measured numbers")
COMPILE_S = "11-43"
COMPILE_NOTE = (f"biped-slope-env: compiling the walking controller (numba, {COMPILE_S} s on a "
                "2-core machine, once: later runs load it from the cache)")
_noticed = False


def compiled_on_disk() -> bool:
    """Whether numba's cache holds the compiled gait state machine (the first run compiles it).

    numba caches beside the source (``__pycache__``) or under ``NUMBA_CACHE_DIR``.
    """
    own = os.environ.get("NUMBA_CACHE_DIR")
    places = [pathlib.Path(own)] if own else [pathlib.Path(__file__).with_name("__pycache__")]
    return any(next(p.rglob("gait.*.nbi"), None) is not None for p in places if p.is_dir())


def compile_notice() -> None:
    """Say on stderr, once per process, that the controller is about to be compiled, when
    numba's cache does not hold it yet (every ``Walker`` asks before its first tick)."""
    global _noticed
    if _noticed:
        return
    _noticed = True
    if not compiled_on_disk():
        print(COMPILE_NOTE, file=sys.stderr, flush=True)
