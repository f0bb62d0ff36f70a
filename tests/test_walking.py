"""End-to-end: the baseline controller walks in MuJoCo, on its own feet, over unknown slopes."""

from dataclasses import replace

import numpy as np
import pytest
from conftest import walk

from biped_slope_env.controller import gait
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.run import Simulation, run_episode
from biped_slope_env.terrain import Terrain


def _on_slope_errors(log):
    return [abs(t.error_deg) for t in log.truth if t.both_on_slope]


def test_paper_case_walks_and_estimates_the_slope(paper_run):
    """Flat, then an unknown +7.18° from 0.22 m: 10 steps, estimates within 0.3°."""
    sim, log = paper_run
    assert not log.fallen, log.fall_reason
    assert log.steps == 10
    errors = _on_slope_errors(log)
    assert len(errors) >= 5
    assert max(errors) < 0.3
    # the robot really climbed: the last landed foot is on the slope, above its start
    assert sim.plant.terrain.height(log.truth[-1].landed_x_m) > 0.05


# The paper case's per-landing estimates [deg], recorded before issue 5's speed work (the
# Python state machine). Optimisations must not change behaviour: they are pinned to 1e-6 deg
# (numba's and CPython's libm may round differently; the compiled state machine matched these
# to the last bit on this machine).
PAPER_ESTIMATES_DEG = [1.040421410384983, 3.7560179662347486, 6.588541677930374,
                       7.162655568741727, 7.13505523440986, 7.10904450841486,
                       7.0839704512997335, 7.156911130731127, 7.130269533735023,
                       7.104520403524759]


def test_paper_case_estimates_are_unchanged_by_optimisation(paper_run):
    _, log = paper_run
    np.testing.assert_allclose([t.estimate_deg for t in log.truth], PAPER_ESTIMATES_DEG,
                               rtol=0, atol=1e-6)


def test_support_foot_does_not_slip_and_torques_stay_in_limits(paper_run):
    _, log = paper_run
    assert max(t.support_slip_m for t in log.truth) < 0.005
    limits = np.array(DEFAULT_PARAMS.robot.torque_limits_nm * 2)
    assert np.all(log.max_abs_tau <= limits + 1e-9)
    assert log.saturated_ticks / log.ticks < 0.02


def test_flat_ground_estimate_stays_honest(flat_run):
    """Dead reckoning drifts; the swing-leg inclinometer keeps every landing within 0.5°."""
    _, log = flat_run
    assert not log.fallen and log.steps == 10
    assert max(abs(t.error_deg) for t in log.truth) < 0.5
    # and it advanced about D/2 per step
    assert log.truth[-1].landed_x_m == pytest.approx(0.1 * 10 + 0.04, abs=0.03)


@pytest.mark.parametrize("angle, tol", [
    (3.0, 0.5), (5.0, 0.5), (10.0, 0.5), (15.0, 0.5), (20.0, 0.5),
    (-3.0, 1.0), (-5.0, 1.0), (-7.18, 1.0), (-10.0, 1.0),
])
def test_single_slopes_walk_8_steps_with_good_estimates(angle, tol):
    sim, log = walk(((0.22, angle),), 8)
    assert not log.fallen, log.fall_reason
    assert log.steps == 8
    errors = _on_slope_errors(log)
    assert errors, "the robot never stood on the slope with both feet"
    assert max(errors) < tol


def _walks_course(segments, steps):
    """Walk ``segments`` for ``steps`` steps: no fall, every on-slope estimate within 1 deg."""
    sim, log = walk(segments, steps)
    assert not log.fallen, log.fall_reason
    assert log.steps == steps
    errors = _on_slope_errors(log)
    assert errors and max(errors) < 1.0
    return sim.walker.records


# downslopes whose ridge fell under a landing foot's sole centre: all fell before the straddling
# foot was re-placed (issue 13; benchmarks/slope_range.py --sweep measures every start)
@pytest.mark.parametrize("segments", [
    ((0.17, -6.0),),  # the earliest start allowed: fell at step 1
    ((0.27, -7.0),),  # fell at step 2
    ((0.27, -15.0),),  # fell at step 2
    ((0.36, -10.0),),  # fell at step 3
])
def test_a_ridge_under_the_landing_foot_is_walked(segments):
    records = _walks_course(segments, 10)
    # the straddling foot was lifted and set down again, not stood on
    assert any(r.replaced for r in records)


# grounds that fell until the weight transfer after a long step (walker.py): a re-placed foot
# lands a whole D ahead, and the rear foot now waits, the COG lowered, until the COG is over it
@pytest.mark.parametrize("segments, steps", [
    (((0.35, -15.0),), 10),  # fell at step 3 ("torso tilted")
    (((0.2, 8.0), (0.8, -8.0)), 14),  # an up-then-down ridge: fell at step 8
])
def test_after_a_long_step_the_weight_moves_before_the_rear_foot_lifts(segments, steps):
    assert any(r.replaced for r in _walks_course(segments, steps))


# ridges after an uphill that fell because a heel-first arc turned the foot about the edge: the
# heel lifted, the arc's angle kept tracking (the support foot rolled back with it) and the foot
# was taken as landed on a plane 30-40 deg off. An arc whose pivot end leaves the ground now
# stops (gait.py, "pivot lifted"), and the straddle is re-placed
@pytest.mark.parametrize("segments", [
    ((0.2, 12.0), (0.5, -12.0)),  # fell at step 5 ("torso tilted")
    ((0.3, 10.0), (0.6, -6.0)),  # fell at step 7
])
def test_an_arc_whose_pivot_lifts_stops_and_the_ridge_is_walked(segments):
    assert any(r.replaced and r.arc_blocked for r in _walks_course(segments, 14))


# steep uphills that fell at step 5: the new support took the weight with the COG behind its
# heel and rocked back (its pitch 25 -> 70 deg). After every step the rear foot now waits until
# the COG is 1 cm ahead of that heel (gait.TRANSFER_SHORT_MARGIN_M)
@pytest.mark.parametrize("segments", [((0.23, 25.0),), ((0.25, 22.5),)])
def test_on_a_steep_uphill_the_rear_foot_waits_for_the_cog(segments):
    _walks_course(segments, 10)


def test_a_robot_rocking_back_onto_the_landed_heel_ends_double_support_and_walks():
    """+25 deg from 0.38 m fell at step 9: after a toe-first landing the damped double support
    rocked back onto the landed foot's heel alone (its toe and the rear foot off), then off that
    foot too, and the swap found the new support touching nothing. Double support now ends once
    the robot has stood on that heel alone for ``gait.ROCK_DEBOUNCE_S`` with the foot rolled back
    ``gait.ROLL_BACK_RAD`` since touchdown."""
    assert any(r.rocked_back for r in _walks_course(((0.38, 25.0),), 10))


# ridges after an uphill that fell because the re-placed foot landed straddling again and, when
# the rear foot lifted, rolled over the edge in single support: the rear foot is now released
# (no position servo) once the COG is over that foot's heel, and the front foot rolls onto the
# far plane with the weight on it (walker.py, "The foot on the edge")
@pytest.mark.parametrize("segments", [
    ((0.25, 8.0), (0.55, -8.0)),  # fell at step 5 ("torso tilted")
    ((0.25, 10.0), (0.55, -6.0)),  # fell at step 5 ("hip too low")
])
def test_a_foot_resting_on_the_edge_rolls_over_it_with_the_rear_foot_released(segments):
    assert any(r.on_edge for r in _walks_course(segments, 14))


def test_at_a_fast_gait_the_rear_foot_is_released_only_once_the_cog_is_over_the_front_heel():
    """``val``'s -9.5 deg from 0.33 m at T = 1.76 s: the re-placed foot straddles again with its
    heel 1.4 cm before the edge and the COG behind that heel at the swap. Released then
    (``RELEASE_MARGIN_M`` 3 cm behind the heel) the robot rolled back over that heel and fell at
    step 2; held until the COG is over it, the rear foot props it as before."""
    params = replace(DEFAULT_PARAMS, gait=replace(DEFAULT_PARAMS.gait, T_s=1.76))
    terrain = Terrain([(0.3313, -9.511)])
    _, log = run_episode(params, terrain, steps=10,
                         sim=Simulation(params, terrain, payload_kg=0.23))
    assert not log.fallen, log.fall_reason
    assert log.steps == 10


def test_up_then_down_ridge_is_walked():
    """Issue 13's +6 then -9 deg: it fell until the weight transfer (a strict xfail until then),
    and again at step 6 with the rear foot released behind a foot on the edge until a released
    wait whose COG stops short ends (``gait.EDGE_STALL_S``): the edge 10.8 cm ahead of the heel
    carries the COG unrolled."""
    _, log = walk(((0.3, 6.0), (0.7, -9.0)), 10)
    assert not log.fallen and log.steps == 10


def test_touch_debounce_changes_a_state_only_after_enough_ticks_in_a_row():
    """A sensor flips once its reading has disagreed ``need`` ticks in a row (1: the raw one)."""
    block, touch = np.zeros((len(gait.Touch), 4)), np.zeros(4)
    for need in (1, 4):
        block[:] = 0.0
        history = []
        for f in [5.0, 0.0] + [5.0] * 4 + [0.0, 0.0, 5.0]:  # a spike, then a real touch
            touch[0] = f
            history.append(gait._debounce(touch, 2.0, float(need), block)[0])
        if need == 1:
            assert history == [1, 0, 1, 1, 1, 1, 0, 0, 1]
        else:  # the spike is ignored; the touch is seen on its 4th tick; short gaps are too
            assert history == [0, 0, 0, 0, 0, 1, 1, 1, 1]


def test_touch_debounce_keeps_estimates_honest_under_touch_force_noise():
    """0.5 N of touch-force noise (threshold 2 N): without a debounce single-tick spikes pass for
    landings (benchmarks/sensor_noise.py: estimates up to 12° off on the paper's 7.18°); with
    2 ms the paper case walks with the noise-free precision."""
    params = replace(DEFAULT_PARAMS, robot=replace(DEFAULT_PARAMS.robot, touch_debounce_s=0.002))
    terrain = Terrain([(0.22, 7.18)])
    sim = Simulation(params, terrain)
    sim.set_sensor_noise(np.random.default_rng(1), 0.0, 0.5)
    sim, log = run_episode(params, terrain, steps=10, sim=sim)
    assert not log.fallen, log.fall_reason
    assert log.steps == 10
    errors = _on_slope_errors(log)
    assert len(errors) >= 5 and max(errors) < 0.3
