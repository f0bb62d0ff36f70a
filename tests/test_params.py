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
