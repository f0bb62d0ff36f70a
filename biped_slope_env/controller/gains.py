"""The gains block of the controller's workspace: every field of ``params.Gains`` it reads.

``Gain`` is derived from the ``Gains`` dataclass itself, so a gain added there gets its slot
here without another edit; the compiled code reads it by name (``gains[Gain.k4]``). The DOB's
cutoff is not in the block: it becomes the observers' filter coefficient
(``DisturbanceObserver.set_cutoff``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..params import Gains
from .layout import fields

__all__ = ["Gain", "write_gains"]

_NOT_IN_BLOCK = ("dob_cutoff_rad_s",)
Gain = fields("Gain", (f.name for f in dataclasses.fields(Gains) if f.name not in _NOT_IN_BLOCK))


def write_gains(block: np.ndarray, gains: Gains) -> None:
    """Write ``gains`` into a gains block (``len(Gain)`` floats)."""
    for g in Gain:
        block[g] = getattr(gains, g.name)
