"""Shared fixtures: walking runs are expensive, so each terrain is walked once per session."""

from __future__ import annotations

import functools
import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering in the tests (before mujoco loads)

import pytest

from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.run import run_episode
from biped_slope_env.terrain import Terrain


@functools.cache
def walk(segments: tuple = (), steps: int = 10):
    """(sim, log) of the baseline controller on ``segments`` (cached for the session)."""
    return run_episode(DEFAULT_PARAMS, Terrain(list(segments)), steps=steps)


@pytest.fixture(scope="session")
def paper_run():
    return walk(((0.22, 7.18),), 10)


@pytest.fixture(scope="session")
def flat_run():
    return walk((), 10)
