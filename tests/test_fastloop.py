"""The compiled loop: the same ticks as Python's, and MuJoCo's errors as Python exceptions."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from biped_slope_env import fastloop
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.plant import Plant
from biped_slope_env.simulation import Simulation
from biped_slope_env.terrain import Terrain


def test_the_compiled_loop_is_built():
    """``pip install`` builds it; a missing build fails here (and in CI), not silently."""
    assert fastloop.available(), ("biped_slope_env._fastloop is not built: reinstall with a C "
                                  "compiler")


def test_without_the_compiled_loop_a_simulation_says_so_once(monkeypatch, capsys):
    from biped_slope_env import simulation

    monkeypatch.setattr(simulation.fastloop, "available", lambda: False)
    monkeypatch.setattr(simulation, "_noticed_slow_path", False)
    sims = [Simulation(DEFAULT_PARAMS) for _ in range(2)]
    assert all(sim._fast is None for sim in sims)
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "not in use" in err[0] and "about 12% slower" in err[0]


def test_the_c_struct_and_its_ctypes_mirror_agree_and_a_mismatch_is_an_error(monkeypatch):
    import ctypes

    lib = ctypes.CDLL(fastloop._built_library())
    fastloop._check_layout(lib)  # the build under test agrees field for field

    class Shifted(ctypes.Structure):  # a field missing: every later offset moves
        _fields_ = fastloop._Ctx._fields_[1:]

    monkeypatch.setattr(fastloop, "_Ctx", Shifted)
    with pytest.raises(fastloop.LayoutMismatch, match="rebuild it"):
        fastloop._check_layout(lib)


def test_the_pinned_mujoco_has_the_private_log_handler_the_loop_needs():
    """The one private MuJoCo symbol the loop uses is there in the pinned versions; where it
    is not, the loop is not used, and the reason says so."""
    import ctypes
    import os

    import mujoco

    folder = os.path.dirname(mujoco.__file__)
    name = next(f for f in sorted(os.listdir(folder)) if f.startswith("libmujoco."))
    assert hasattr(ctypes.CDLL(os.path.join(folder, name)), fastloop.PRIVATE_LOG_HANDLER)
    assert fastloop.available() and fastloop.unavailable_reason == ""


def test_the_compiled_loop_gives_the_python_ticks_to_the_last_bit():
    """4 s of walking onto the paper's slope, a landing among them: every torque, the landing
    records, the clock and the final state equal the tick-by-tick loop's."""
    terrain = Terrain([(0.22, 7.18)])
    fast, slow = Simulation(DEFAULT_PARAMS, terrain), Simulation(DEFAULT_PARAMS, terrain)
    slow._fast = None  # Python, tick by tick
    logs = fast.record_torques(), slow.record_torques()
    for sim in (fast, slow):
        for n in (200, 37, 1, 2000, 3000, 2762):  # batches that do and do not end on a check
            assert not sim.run(n)
    assert len(fast.walker.records) >= 1
    assert np.array_equal(np.array(logs[0]), np.array(logs[1])) and len(logs[0]) == 8000
    assert fast.walker.records == slow.walker.records
    assert fast.time == slow.time
    assert np.array_equal(fast.plant.data.qpos, slow.plant.data.qpos)


def test_a_mujoco_error_in_the_compiled_loop_is_a_named_python_exception(tmp_path,
                                                                         monkeypatch):
    """A model whose arena is too small overflows MuJoCo's stack in the first contact-rich
    step: inside the compiled loop that is ``SimulationError`` with MuJoCo's message, not an
    exit or an abort; nothing goes to MUJOCO_LOG.TXT; and the process steps on afterwards."""
    monkeypatch.chdir(tmp_path)
    small = Plant(DEFAULT_PARAMS, Terrain([]), arena="17K")
    sim = Simulation(DEFAULT_PARAMS, plant=small)
    assert sim._fast is not None
    with pytest.raises(fastloop.SimulationError, match="mj_stackAlloc: out of memory"):
        sim.run(2000)
    assert not pathlib.Path("MUJOCO_LOG.TXT").exists()
    ok = Simulation(DEFAULT_PARAMS, Terrain([]))  # the loop still works for a sound model
    assert not ok.run(2000)


def test_a_checkout_that_shadows_an_installed_build_loads_the_installed_one(monkeypatch):
    """Run from a checkout with no build of its own (a non-editable install elsewhere), the
    loop comes from the installed distribution's files."""
    import builtins
    import importlib.metadata
    import pathlib

    built = pathlib.Path(fastloop._built_library())
    real_import = builtins.__import__

    def no_local_build(name, globals=None, locals=None, fromlist=(), level=0):
        if level == 1 and fromlist and "_fastloop" in fromlist:
            raise ImportError("no _fastloop in this checkout")
        return real_import(name, globals, locals, fromlist, level)

    class File(pathlib.PurePosixPath):
        def locate(self):
            return built

    class Dist:
        files = [File("biped_slope_env/__init__.py"), File(f"biped_slope_env/{built.name}")]

    monkeypatch.setattr(builtins, "__import__", no_local_build)
    monkeypatch.setattr(importlib.metadata, "distribution", lambda name: Dist())
    assert fastloop._built_library() == str(built)
    monkeypatch.setattr(Dist, "files", [File("biped_slope_env/__init__.py")])
    assert fastloop._built_library() is None  # neither: the slow path, with its reason


def test_the_c_fall_checks_are_pythons_for_every_fall_code():
    """The C loop's fall checks (``_fastloop.c``'s ``fall_check``, its own ground height) give
    ``Simulation.check_fall``'s reason on the same states: standing, the hip just above and just
    below its bound over every segment of a ridged course, the torso tilted past its bound, a
    body touching the ground, a non-finite state and MuJoCo's bad-state warning."""
    from biped_slope_env.simulation import FALL_HIP_HEIGHT_M, FALL_TILT_RAD

    terrain = Terrain([(0.25, 9.0), (0.55, -12.0), (0.8, 4.0), (1.1, 0.0)])
    sim = Simulation(DEFAULT_PARAMS, terrain)
    sim.run(2000)
    start = sim.plant.data.qpos.copy(), sim.plant.data.qvel.copy()
    d, p = sim.plant.data, sim.plant

    def both(change) -> tuple[str, str]:
        d.qpos[:], d.qvel[:] = start
        p.body_contacts[:] = 0.0
        p.warning_counters[:] = 0
        change()
        sim.fallen, sim.fall_reason = False, ""
        python = sim.fall_reason if sim.check_fall() else ""
        return sim._fast.fall_reason(sim.walker), python

    cases = {"standing": lambda: None,
             "tilted": lambda: d.qpos.__setitem__(2, FALL_TILT_RAD + 1e-6),
             "tilted back": lambda: d.qpos.__setitem__(2, -FALL_TILT_RAD - 1e-6),
             "body contact": lambda: p.body_contacts.__setitem__(3, 1.0),
             "nan": lambda: d.qvel.__setitem__(4, np.nan),
             "warning": lambda: p.warning_counters.__setitem__(p.BAD_WARNINGS[0], 1)}
    for x in np.linspace(0.0, 1.5, 61):  # the hip over every segment, either side of the bound
        for dz in (-1e-9, 1e-9):
            def hip(x=x, dz=dz):
                d.qpos[0], d.qpos[1] = x, terrain.height(x) + FALL_HIP_HEIGHT_M + dz
            cases[f"hip at {x:.3f} {dz:+g}"] = hip
    seen = set()
    for name, change in cases.items():
        c, python = both(change)
        assert c == python, name
        seen.add(python)
    assert seen == {"", *fastloop.FALL_REASONS.values()}  # every code, and none


@pytest.mark.parametrize("seed, action, reason", [
    (2, [0.715, -0.933, 0.459, -0.649, 0.726, 0.083], "torso tilted"),
    (8, [-0.832, 0.665, 0.574, -0.521, 0.753, -0.883], "hip too low"),
])
def test_a_falling_episode_is_the_same_through_either_loop(seed, action, reason):
    """Episodes that fall, walked through the C loop and tick by tick: the same fall, at the
    same tick, after the same torques."""
    import gymnasium as gym

    import biped_slope_env  # noqa: F401

    def walk(fast: bool):
        env = gym.make("BipedSlope-v0", step_period_s=(0.8, 3.0), payload_kg=(0, 8),
                       friction=(0.3, 1.0)).unwrapped
        env.reset(seed=seed)
        if not fast:
            env.sim._fast = None
        log = env.sim.record_torques()
        for _ in range(300):
            _, _, term, trunc, info = env.step(np.array(action, np.float32))
            if term or trunc:
                break
        return info["fall_reason"], env.sim.ticks, np.array(log)

    (r1, t1, tau1), (r2, t2, tau2) = walk(True), walk(False)
    assert r1 == r2 == reason and t1 == t2
    assert np.array_equal(tau1, tau2)
