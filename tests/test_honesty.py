"""The physics is real and the slope is unknown to the controller."""

import ast
import pathlib
import subprocess
import sys

import mujoco
import numpy as np
import pytest

import biped_slope_env
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.plant import JOINTS, Plant

CONTROLLER = pathlib.Path(biped_slope_env.__file__).parent / "controller"


def test_model_has_no_equality_or_weld_and_a_floating_base():
    m = Plant(DEFAULT_PARAMS).model
    assert m.neq == 0  # no equality constraint (weld, connect, joint coupling) anywhere
    assert m.nmocap == 0
    torso = m.body("torso").id
    assert m.body_parentid[torso] == 0  # the robot hangs from the world by its root joints only
    root = [m.joint(j) for j in ("root_x", "root_z", "root_pitch")]
    assert [int(j.type[0]) for j in root] == [
        mujoco.mjtJoint.mjJNT_SLIDE, mujoco.mjtJoint.mjJNT_SLIDE, mujoco.mjtJoint.mjJNT_HINGE]
    actuated = {m.actuator_trnid[a, 0] for a in range(m.nu)}
    assert actuated == {m.joint(j).id for j in JOINTS}  # the root is not actuated
    assert all(m.actuator_ctrllimited[a] for a in range(m.nu))
    limits = np.array(DEFAULT_PARAMS.robot.torque_limits_nm * 2)
    np.testing.assert_allclose(m.actuator_ctrlrange[:, 1], limits)


def test_legs_do_not_collide_with_each_other():
    m = Plant(DEFAULT_PARAMS).model
    robot = [g for g in range(m.ngeom) if m.body_rootid[m.geom_bodyid[g]] == m.body("torso").id]
    for a in robot:
        for b in robot:
            assert not (m.geom_contype[a] & m.geom_conaffinity[b])


def test_controller_imports_no_mujoco_and_no_terrain():
    # statically: no import statement in the package names them
    for path in CONTROLLER.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [("." * node.level) + (node.module or "")]
            for n in names:
                assert "mujoco" not in n and "terrain" not in n and "plant" not in n, (path, n)
    # and at run time: importing the controller loads neither
    code = ("import sys, biped_slope_env.controller.walker; "
            "bad = [m for m in sys.modules if m.startswith('mujoco') or m.endswith('terrain') "
            "or m.endswith('plant')]; print(bad); sys.exit(1 if bad else 0)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_terrain_moves_without_recompiling_and_collides_where_it_says():
    from biped_slope_env.terrain import Terrain

    plant = Plant(DEFAULT_PARAMS)
    m, d = plant.model, plant.data
    for terrain in (Terrain([(0.22, 7.18)]), Terrain([(0.3, -12.0), (0.9, 20.0)])):
        plant.set_terrain(terrain)
        d.qpos[:] = 0
        d.qpos[0] = 50.0  # the robot out of the way of the rays
        mujoco.mj_forward(m, d)
        geomid = np.zeros(1, dtype=np.int32)
        for x in np.linspace(-0.5, 2.0, 41):
            dist = mujoco.mj_ray(m, d, np.array([x, 0.0, 5.0]), np.array([0, 0, -1.0]),
                                 None, 1, -1, geomid)
            assert 5.0 - dist == pytest.approx(terrain.height(x), abs=1e-9)
        # contacts (the midphase reads the moved bounding volumes): a foot pressed into the
        # ground far along the course touches it
        d.qpos[:] = 0
        d.qpos[0], d.qpos[1] = 1.5, terrain.height(1.5) + 0.398
        mujoco.mj_forward(m, d)
        assert d.ncon > 0


_BLOCK = """
import importlib.abc, sys
class Block(importlib.abc.MetaPathFinder):
    def __init__(self, names): self.names = names
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in self.names:
            raise ModuleNotFoundError(f"No module named {name!r} (blocked by the test)")
sys.meta_path.insert(0, Block(BLOCKED))
"""


def _run_without(blocked: set[str], *lines: str) -> None:
    """Run ``lines`` in a fresh interpreter where importing ``blocked`` packages fails."""
    code = _BLOCK.replace("BLOCKED", repr(blocked)) + "\n".join(lines) + "\n"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_controller_runs_without_gymnasium_and_mujoco_installed():
    _run_without({"gymnasium", "mujoco"},
                 "import numpy as np",
                 "from biped_slope_env.params import DEFAULT_PARAMS",
                 "from biped_slope_env.controller.walker import Walker",
                 "w = Walker(DEFAULT_PARAMS)",
                 "tau = w.step(0.0, np.zeros(6), np.zeros(6), np.full(4, 10.0))",
                 "assert tau.shape == (6,) and np.all(np.isfinite(tau))")


def test_plant_and_run_import_without_gymnasium():
    _run_without({"gymnasium"},
                 "from biped_slope_env.params import DEFAULT_PARAMS",
                 "from biped_slope_env.simulation import run_episode",
                 "from biped_slope_env.terrain import Terrain",
                 "sim, log = run_episode(DEFAULT_PARAMS, Terrain([]), steps=1)",
                 "assert log.steps == 1 and not log.fallen")
