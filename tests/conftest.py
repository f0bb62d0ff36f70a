"""Shared fixtures: walking runs are expensive, so each terrain is walked once per session."""

from __future__ import annotations

import functools
import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering in the tests (before mujoco loads)

import ctypes  # noqa: E402

import pytest  # noqa: E402

from biped_slope_env.params import DEFAULT_PARAMS  # noqa: E402
from biped_slope_env.simulation import Simulation, run_episode  # noqa: E402
from biped_slope_env.terrain import Terrain  # noqa: E402


class _LogConfig(ctypes.Structure):  # MuJoCo's mjLogConfig
    _fields_ = [("logto_console", ctypes.c_ubyte), ("logto_file", ctypes.c_ubyte),
                ("logfile", ctypes.c_char * 1024), ("topics", ctypes.c_int)]


def _no_mujoco_log_file() -> None:
    """MuJoCo writes its warnings to MUJOCO_LOG.TXT in the working directory; the tests that
    provoke them run in the checkout, so the file is turned off for the test run."""
    import mujoco

    folder = os.path.dirname(mujoco.__file__)
    name = next(f for f in sorted(os.listdir(folder)) if f.startswith("libmujoco."))
    lib = ctypes.CDLL(os.path.join(folder, name))
    lib.mju_getLogConfig.restype = _LogConfig
    lib.mju_setLogConfig.argtypes = [_LogConfig]
    config = lib.mju_getLogConfig()
    config.logto_file = 0
    lib.mju_setLogConfig(config)


def pytest_configure(config):
    _no_mujoco_log_file()

    if not hasattr(config, "workerinput"):  # the main process, before any pytest-xdist worker
        Simulation(DEFAULT_PARAMS).run(1)  # compile the controller once (numba caches it)


def pytest_sessionstart(session):
    _no_mujoco_log_file()  # in every pytest-xdist worker too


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


@pytest.fixture(scope="session", autouse=True)
def _sb3_logs_in_pytests_folder(tmp_path_factory):
    """SB3 makes a log folder per run (by default /tmp/SB3-<date>): the tests' go into pytest's
    own temporary folder (the runs they start as commands inherit it)."""
    saved = os.environ.get("SB3_LOGDIR")
    os.environ["SB3_LOGDIR"] = str(tmp_path_factory.mktemp("sb3-logs"))
    yield
    if saved is None:
        os.environ.pop("SB3_LOGDIR", None)
    else:
        os.environ["SB3_LOGDIR"] = saved
