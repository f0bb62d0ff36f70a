"""End-to-end: the baseline controller walks in MuJoCo, on its own feet, over unknown slopes."""

from dataclasses import replace

import numpy as np
import pytest
from conftest import walk

from biped_slope_env.controller import gait
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.simulation import Simulation, run_episode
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


# The paper case's per-landing estimates [deg], as the Python state machine computed them before
# the controller was compiled. Optimisations must not change behaviour: they are pinned to 1e-6 deg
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


# downslopes whose ridge falls under a landing foot's sole centre: without re-placing the
# straddling foot they fall (benchmarks/slope_range.py --sweep measures every start)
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


def _swaps(segments, steps: int, params=DEFAULT_PARAMS) -> tuple[list[dict], object]:
    """Walk ``segments`` tick by tick and record, for every step after a landing, what the
    weight transfer saw: the stance (the rear sole point's distance behind the new support's),
    the COG (x, in the controller's frame) and the bound it must pass (``Target.sx_min``) at the
    swap and when the swing's clock starts (the rear foot held until then), how long the clock
    was held, and how far the COG was lowered meanwhile."""
    from biped_slope_env.controller.gait import State
    from biped_slope_env.controller.nullspace import Target

    sim = Simulation(params, Terrain(list(segments)))
    w, out, rec = sim.walker, [], None
    t_end = params.gait.course_time_limit_s(steps)
    while sim.time < t_end and len(w.records) < steps:
        phase_before = w.phase
        sim.tick()
        if sim.check_fall():
            break
        if phase_before == gait.DOUBLE and w.phase == gait.SWING and w.records:
            rec = dict(stance=-float(w.kin.pts[7, 0]), cog_at_swap=float(w.kin.cog[0]),
                       bound_at_swap=float(w._targets[Target.sx_min]), lowered=0.0,
                       cog_at_start=None, bound_at_start=None, held_s=0.0,
                       replaced=w.records[-1].replaced, alpha=w.alpha)
            out.append(rec)
        if rec is not None and rec["cog_at_start"] is None and w.phase == gait.SWING:
            rec["lowered"] = max(rec["lowered"], float(w._targets[Target.h_drop_d]))
            if w.swing_clock * w.params.gait.T_s >= 0.01:  # the clock runs: the wait is over
                rec.update(cog_at_start=float(w.kin.cog[0]), held_s=float(w._s[State.paused_s]),
                           bound_at_start=float(w._targets[Target.sx_min]))
    return out, sim


def _check_waits(swaps: list[dict]) -> None:
    """Every swing's clock started only once the COG had passed its bound (or after the
    longest wait allowed)."""
    for r in swaps:
        if r["cog_at_start"] is not None and r["held_s"] < gait.TRANSFER_MAX_S:
            assert r["cog_at_start"] >= r["bound_at_start"] - 1e-4, r


# a re-placed foot lands a whole D ahead of the support: the rear foot waits, the COG lowered,
# until the COG is at least 3 cm ahead of the front foot's heel. Without the wait these grounds
# fall (at steps 3 and 8: the front foot takes the weight with the COG behind its heel)
@pytest.mark.parametrize("segments, steps", [
    (((0.35, -15.0),), 10),
    (((0.2, 8.0), (0.8, -8.0)), 14),  # an up-then-down ridge
])
def test_after_a_long_step_the_weight_moves_before_the_rear_foot_lifts(segments, steps):
    swaps, sim = _swaps(segments, steps)
    assert not sim.fallen and len(sim.walker.records) == steps, sim.fall_reason
    long = [r for r in swaps if r["stance"] > gait.TRANSFER_STANCE_M]
    assert long and all(r["replaced"] for r in long)
    heel = DEFAULT_PARAMS.robot.L8_heel_m
    for r in long:
        assert r["bound_at_swap"] >= (gait.TRANSFER_MARGIN_M - heel) * np.cos(r["alpha"]) - 1e-9
        assert r["cog_at_swap"] < r["bound_at_swap"]  # the COG was behind: the foot had to wait
        assert r["held_s"] > 0.1  # ... and it did
        assert r["lowered"] == pytest.approx(gait.TRANSFER_LOWER_M)
    _check_waits(swaps)


# steep uphills: steps shorten and the COG can end double support behind the front foot's heel,
# which then takes the weight on its heel and rocks back (without the wait these fall at step
# 5). After every step the rear foot waits until the COG is 1 cm ahead of that heel, not lowered
@pytest.mark.parametrize("segments", [((0.23, 25.0),), ((0.25, 22.5),)])
def test_on_a_steep_uphill_the_rear_foot_waits_for_the_cog(segments):
    swaps, sim = _swaps(segments, 10)
    assert not sim.fallen and len(sim.walker.records) == 10, sim.fall_reason
    short = [r for r in swaps if r["stance"] <= gait.TRANSFER_STANCE_M]
    heel = DEFAULT_PARAMS.robot.L8_heel_m
    for r in short:
        assert r["bound_at_swap"] == pytest.approx(
            (gait.TRANSFER_SHORT_MARGIN_M - heel) * np.cos(r["alpha"]))
        assert r["lowered"] == 0.0
    waited = [r for r in short if r["cog_at_swap"] < r["bound_at_swap"]
              and r["cog_at_start"] is not None]
    assert waited and all(r["held_s"] > 0 for r in waited)  # needed here, and it held
    _check_waits(swaps)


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
# far plane with the weight on it (docs/controller.md, "A foot resting on the edge")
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
    """+6 then -9 deg: the edge lies 10.8 cm ahead of the re-placed foot's heel, so the released
    COG stops short of the bound; the wait ends once it stalls (``gait.EDGE_STALL_S``) and the
    foot carries the robot unrolled."""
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
