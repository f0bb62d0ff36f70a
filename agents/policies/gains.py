"""A gains file, constant or schedule, as a policy: what a residual learner acts around."""

from __future__ import annotations

import json
import pathlib

from .constant import ConstantPolicy
from .schedule import SchedulePolicy

__all__ = ["load_gains"]


def load_gains(path: str | pathlib.Path):
    """A gains file, constant (``{"action": ...}``) or schedule (``{"inputs": ...}``), as a
    policy (a config's ``action_offset``)."""
    path = pathlib.Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such gains file") from None
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not a gains file ({e})") from None
    if isinstance(data, dict) and "inputs" in data:
        return SchedulePolicy.load(path)
    return ConstantPolicy.load(path)
