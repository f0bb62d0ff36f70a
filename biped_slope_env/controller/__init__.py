"""The paper's walking controller. Imports neither MuJoCo nor the terrain module."""

from __future__ import annotations

import os
import pathlib

__all__ = ["compiled_on_disk"]

# what a first run costs to compile (numba, on this project's 2-core machine), said to the user
COMPILE_NOTE = ("compiling the walking controller (numba, about 10 s, once: later runs load it "
                "from the cache)")


def compiled_on_disk() -> bool:
    """Whether numba's cache holds the compiled gait state machine (the first run compiles it).

    numba caches beside the source (``__pycache__``) or under ``NUMBA_CACHE_DIR``.
    """
    places = [pathlib.Path(__file__).with_name("__pycache__")]
    if os.environ.get("NUMBA_CACHE_DIR"):
        places.append(pathlib.Path(os.environ["NUMBA_CACHE_DIR"]))
    return any(next(p.rglob("gait.*.nbi"), None) is not None for p in places if p.is_dir())
