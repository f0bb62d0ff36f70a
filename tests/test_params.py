import dataclasses

import pytest

from biped_slope_env.params import DEFAULT_PARAMS, Gains, GaitParams, Params, RobotParams, SimParams


def test_table_1_and_gait_are_the_papers():
    r, g = DEFAULT_PARAMS.robot, DEFAULT_PARAMS.gait
    assert (r.L0_m, r.L1_m, r.L2_m, r.L3_m, r.L7_toe_m, r.L8_heel_m) == (
        0.080, 0.160, 0.160, 0.216, 0.160, 0.080)
    assert (r.ankle_mass_kg, r.knee_mass_kg, r.hip_mass_kg, r.torso_mass_kg, r.sole_mass_kg) == (
        3.6, 3.6, 7.2, 0.5, 0.6)
    assert r.total_mass_kg == pytest.approx(23.3)
    assert (g.D_m, g.H_m, g.T_s) == (0.20, 0.05, 3.0)


@pytest.mark.parametrize("cls, field, value", [
    (RobotParams, "L1_m", -0.1),
    (RobotParams, "hip_mass_kg", 0.0),
    (RobotParams, "friction", float("nan")),
    (GaitParams, "T_s", -3.0),
    (GaitParams, "D_m", 0.0),
    (Gains, "k4", -1.0),
    (SimParams, "dt_s", 0.01),
])
def test_bad_values_are_clear_errors(cls, field, value):
    with pytest.raises(ValueError, match=field):
        cls(**{field: value})


def test_params_are_frozen_and_cross_checked():
    with pytest.raises(dataclasses.FrozenInstanceError):
        DEFAULT_PARAMS.gait.T_s = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="hip_height_m"):
        Params(gait=GaitParams(hip_height_m=0.5))
    assert DEFAULT_PARAMS.with_gains(k4=1.0).gains.k4 == 1.0


def test_every_module_constant_outside_params_is_listed_where_the_docs_say_it_lives():
    """``docs/controller.md`` ("Where the numbers live") names every numeric module constant
    of the controller, plant, simulation, terrain and conditions modules, in its module's row."""
    import ast
    import pathlib
    import re

    root = pathlib.Path(__file__).resolve().parents[1]
    page = (root / "docs" / "controller.md").read_text().split("## Where the numbers live")[1]
    rows = {m.group(1): set(re.findall(r"`([A-Z][A-Z0-9_]+)`", m.group(2)))
            for m in re.finditer(r"^\| `([\w/]+\.py)` \| (.*?) \|", page, re.M)}

    def numeric(node) -> bool:
        return (isinstance(node, ast.Constant) and isinstance(node.value, (int, float))
                and not isinstance(node.value, bool)) or (
            isinstance(node, (ast.BinOp, ast.UnaryOp, ast.Call, ast.Tuple))
            and all(numeric(n) or isinstance(n, (ast.Attribute, ast.Name, ast.operator,
                                                 ast.unaryop, ast.Load))
                    for n in ast.iter_child_nodes(node))
            and any(isinstance(n, ast.Constant) for n in ast.walk(node)))

    for module in ("controller/gait.py", "controller/nullspace.py",
                   "controller/inclinometer.py", "plant.py", "simulation.py", "terrain.py"):
        tree = ast.parse((root / "biped_slope_env" / module).read_text())
        found = {t.id for node in tree.body if isinstance(node, ast.Assign) and numeric(node.value)
                 for t in node.targets if isinstance(t, ast.Name) and t.id.isupper()}
        found -= {"SETTLE", "SWING", "ARC", "DOUBLE"}  # the phases' codes, not quantities
        assert found == rows[module], module
