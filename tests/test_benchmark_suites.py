"""The stratified suites: their roles, their cells, and what reaches the plant."""

import json
from collections import Counter

import gymnasium as gym
import numpy as np
import pytest

import biped_slope_env  # noqa: F401  (registers BipedSlope-v0)
from agents.policies import run_job
from agents.policies.schedule import SchedulePolicy, write_schedule
from agents.training.run import TrainArgs, prepare
from agents.training.selection import eval_subset
from biped_slope_env.benchmark import EpisodeSpec
from biped_slope_env.benchmark.stratified import (
    CHANGE,
    FAMILIES,
    PATCH,
    PATCH_FRICTION,
    PAYLOAD_BANDS_KG,
    T_BANDS_S,
    cells,
    stratified_suite,
)
from biped_slope_env.benchmark.suite_env import SuiteEnv
from biped_slope_env.benchmark.suites import suite
from biped_slope_env.terrain import Terrain


def _key(s: EpisodeSpec):
    return (s.terrain.segments, tuple(sorted(s.conditions.items())), s.seed)


def test_val_is_the_same_episodes_for_every_training_seed():
    runs = [prepare(TrainArgs(out=f"/nonexistent/{seed}", seed=seed)) for seed in (0, 7)]
    first, second = ([_key(s) for s in run.eval_suite] for run in runs)
    assert first == second == [_key(s) for s in stratified_suite("val")]
    assert [_key(s) for s in suite("val", 5, seed=3)] == first  # --episodes/--seed do not apply


def test_selection_on_val_and_val_changing_walks_a_spread_subset_of_each():
    run = prepare(TrainArgs(out="/nonexistent/x", eval_sets=["val", "val_changing"],
                            eval_episodes=43))
    walked = [_key(s) for s in run.eval_suite]
    val, changing = stratified_suite("val"), stratified_suite("val_changing")
    assert len(run.eval_suite) == len(set(walked)) == 86
    assert walked[:43] == [_key(s) for s in eval_subset(val, 43)]  # val's usual subset
    from_changing = run.eval_suite[43:]
    assert {_key(s) for s in from_changing} <= {_key(s) for s in changing}
    assert sorted(Counter(s.cell for s in from_changing).values()) == [21, 22]  # both cells


@pytest.mark.parametrize("role, other", [("val", "dev"), ("val_changing", "dev"),
                                         ("val", "dev2"), ("val_changing", "dev2"),
                                         ("dev", "dev2"), ("val", "final"), ("dev", "final"),
                                         ("dev2", "final"), ("val", "select"),
                                         ("select", "dev2"), ("select", "final")])
def test_the_fixed_suites_share_no_episode(role, other):
    val, heldout = suite(role, 1), suite(other, 1)
    assert len(heldout) >= 200
    assert not {_key(s) for s in val} & {_key(s) for s in heldout}
    assert not {s.seed for s in val} & {s.seed for s in heldout}
    assert not {s.terrain.segments for s in val if s.terrain.segments} & \
        {s.terrain.segments for s in heldout if s.terrain.segments}


def test_val_changing_is_96_distinct_changing_courses_none_of_them_vals():
    specs = suite("val_changing", 1)
    assert [s.cell for s in specs] == [CHANGE] * 48 + [PATCH] * 48
    assert len({_key(s) for s in specs}) == 96
    assert not {s.seed for s in specs} & {s.seed for s in stratified_suite("val")}


@pytest.mark.parametrize("role, per_cell, change", [("val", 3, 12), ("dev", 5, 30)])
def test_every_cell_is_covered_by_distinct_draws_within_its_bands(role, per_cell, change):
    specs = stratified_suite(role)
    assert len({_key(s) for s in specs}) == len(specs)  # no episode repeats another
    counts = {c: sum(s.cell == c for s in specs) for c in cells()}
    assert counts.pop(CHANGE) == counts.pop(PATCH) == change
    assert set(counts.values()) == {per_cell} and len(counts) == len(FAMILIES) * 3 * 2
    for s in specs:
        if s.cell == CHANGE:
            assert len(s.terrain.segments) == 5 and s.conditions["payload_add_kg"] >= 2.5
            continue
        if s.cell == PATCH:
            assert len(s.terrain.segments) == 5 and "payload_add_kg" not in s.conditions
            assert PATCH_FRICTION[0] <= s.conditions["patch_friction"] <= PATCH_FRICTION[1]
            continue
        family, t_band, p_band = s.cell.split("|")
        lo, hi = T_BANDS_S[t_band]
        assert lo <= s.conditions["step_period_s"] <= hi
        lo, hi = PAYLOAD_BANDS_KG[p_band]
        assert lo <= s.conditions["payload_kg"] <= hi
        angles = [a for _, a in s.terrain.segments]
        if family == "ridge":
            assert angles[0] > 0 > angles[1]
        if family == "valley":
            assert angles[0] < 0 < angles[1]
        if family == "flat":
            assert angles == []


def test_the_heldout_design_resolves_where_policies_differ_scoring_episodes_over_variants():
    """20 episodes in every cell some policy fails, 4 where every policy walked every dev
    episode, 150 change and 150 patch courses of the second design; each episode walked as
    HELDOUT["variants"] variants that share everything but their nuisances (friction drawn
    anew, slopes jittered within PERTURBATION), each with its own seed."""
    from biped_slope_env.benchmark.spec import PERTURBATION
    from biped_slope_env.benchmark.stratified import HELDOUT, SATURATED, heldout_suite

    specs = stratified_suite("dev2")
    k = HELDOUT["variants"]
    assert k >= 2 and len({s.seed for s in specs}) == len(specs)
    groups: dict[str, list] = {}
    for s in specs:
        groups.setdefault(s.group, []).append(s)
    assert set(map(len, groups.values())) == {k}
    per_cell = Counter(g[0].cell for g in groups.values())
    assert per_cell.pop(CHANGE) == per_cell.pop(PATCH) == 150
    assert {c: n for c, n in per_cell.items() if c in SATURATED} == dict.fromkeys(SATURATED, 4)
    assert {n for c, n in per_cell.items() if c not in SATURATED} == {20}
    assert len(per_cell) == len(FAMILIES) * 3 * 2
    same_friction = sum(len({s.conditions["friction"] for s in g}) < k for g in groups.values())
    assert same_friction < 0.02 * len(groups)  # drawn anew per variant (equal when rounding ties)
    for g in groups.values():
        first = g[0]
        assert {s.cell for s in g} == {first.cell}
        same = {k: v for k, v in first.conditions.items() if k != "friction"}
        assert all({k: v for k, v in s.conditions.items() if k != "friction"} == same for s in g)
        for s in g[1:]:
            assert len(s.terrain.segments) == len(first.terrain.segments)
            for (x0, a0), (x1, a1) in zip(first.terrain.segments, s.terrain.segments,
                                          strict=True):
                assert abs(x1 - x0) <= 2 * PERTURBATION["start_jitter_m"] + 0.011
                assert abs(a1 - a0) <= 2 * PERTURBATION["angle_jitter_deg"] + 1e-9
                assert (a0 == 0) == (a1 == 0)
        if first.cell in (CHANGE, PATCH):  # the second design: up, flat, down, flat
            assert len(first.terrain.segments) == 4 and first.terrain.segments[-1][1] == 0
        if first.cell == CHANGE:
            assert 2 <= first.conditions["payload_add_step"] <= 6
    twin = heldout_suite(seed=59_000)  # the same design from other seeds: to time it on
    assert len(twin) == len(specs) and not {s.seed for s in twin} & {s.seed for s in specs}
    with pytest.raises(ValueError, match="dev2.*fixed"):
        stratified_suite("dev2", per_cell=2)


def test_an_episode_record_names_its_variant_group():
    from biped_slope_env.benchmark.stratified import heldout_suite

    spec = next(s for s in heldout_suite(seed=59_000) if s.cell.startswith("flat|T1.6"))
    r = run_job(("baseline", spec, False, False))
    assert r["group"] == spec.group and r["seed"] == spec.seed and r["success"]
    assert "group" not in run_job(("baseline", stratified_suite("val")[0], False, False))


def test_the_patch_courses_left_every_other_episode_as_it_was():
    """They come from a random stream of their own: the episodes before them are the ones
    the first dev run walked (its first and last seeds pinned here)."""
    for role, n in (("dev", 240), ("val", 138)):
        with_patch = stratified_suite(role)
        without = stratified_suite(role, patch=0)
        assert [_key(s) for s in with_patch[:n]] == [_key(s) for s in without]
        assert {s.cell for s in with_patch[n:]} == {PATCH}
    dev = stratified_suite("dev")
    assert (dev[0].seed, dev[239].seed) == (1616604604, 68577792)


def test_a_friction_patch_is_ground_of_its_own_friction_and_slippery_ground_slides():
    """The patch is a ground box of its own: contacts on it take its friction, contacts off it
    the episode's. On +15 deg at T = 2 s with the hand-tuned gains, a flat-loaded stance foot
    on the patch slides back down the slope by 2 mm at mu 1, and the course is walked; at
    mu 0.3 it is still walked; at mu 0.05 the foot slides by centimetres and the robot falls."""
    def walk(mu):
        env = gym.make("BipedSlope-v0", course_steps=10)
        env.reset(seed=0, options={"terrain": [(0.25, 15.0)], "conditions": dict(
            step_period_s=2.0, patch_friction=mu, patch_start_m=0.3, patch_length_m=0.6)})
        plant = env.unwrapped.sim.plant
        data = plant.data
        frictions, slide, start = set(), 0.0, {}
        while True:
            _, _, term, trunc, info = env.step(np.zeros(6))
            for c in data.contact[:data.ncon]:
                if {c.geom1, c.geom2} & plant.foot_geoms:  # a sole on a ground box
                    ground = c.geom1 if c.geom2 in plant.foot_geoms else c.geom2
                    on = bool(0.3 <= data.geom_xpos[ground][0] < 0.9)  # the box's centre
                    frictions.add((on, round(float(c.friction[0]), 6)))
            for k, side in enumerate("LR"):  # a foot loaded at toe and heel, on the patch
                x = plant.sole_point(side)[0]
                if min(plant.touch[2 * k], plant.touch[2 * k + 1]) > 5.0 and 0.3 <= x < 0.9:
                    start.setdefault(side, x)
                    slide = max(slide, start[side] - x)  # how far it went back down
                else:
                    start.pop(side, None)
            if term or trunc:
                env.close()
                return frictions, slide, info

    frictions, slide, info = walk(1.0)
    assert frictions == {(True, 1.0), (False, 1.0)}
    assert info["steps_completed"] == 10 and not info["fallen"] and slide < 0.005
    frictions, slide, info = walk(0.3)
    assert frictions == {(True, 0.3), (False, 1.0)}
    assert info["steps_completed"] == 10 and not info["fallen"]
    frictions, slide, info = walk(0.05)
    assert (True, 0.05) in frictions
    assert info["fallen"] and slide > 0.02


def test_a_payload_picked_up_mid_course_reaches_the_plant_and_the_walk_goes_on():
    env = gym.make("BipedSlope-v0", payload_kg=0.0, payload_add_kg=1.0, payload_add_step=2,
                   course_steps=4)
    env.reset(seed=0)
    base = env.unwrapped
    plant = base.sim.plant
    payload = plant.model.body("payload").id
    seen = []  # (steps landed, payload mass, hip x) after each decision
    while True:
        _, _, term, trunc, info = env.step(np.zeros(6))
        seen.append((info["steps_completed"], plant.model.body_mass[payload], plant.hip_x_m()))
        if term or trunc:
            break
    assert all(m == 0.0 for n, m, _ in seen if n < 2) and all(m == 1.0 for n, m, _ in seen
                                                              if n > 2)
    i = next(i for i, (_, m, _) in enumerate(seen) if m == 1.0)
    assert abs(seen[i][2] - seen[i - 1][2]) < 0.02  # the state was kept: no jump
    assert info["steps_completed"] == 4 and not info["fallen"]
    assert info["conditions"]["payload_add_kg"] == 1.0
    env.close()


def test_schedule_runs_through_the_same_path_as_every_other_policy(tmp_path):
    action = [0.3, -0.2, 0.1, 0.2, -0.1, 0.05]
    (tmp_path / "c.json").write_text(json.dumps({"action": action}))
    write_schedule(tmp_path / "s.json", ["step_period_s"], [[1.0, 3.0]], [action, action])
    spec = EpisodeSpec(Terrain([(0.22, 7.18)]), {"course_steps": 2, "step_period_s": 2.0}, 5)
    by_schedule = run_job((f"schedule:{tmp_path / 's.json'}", spec, False, False))
    by_constant = run_job((f"constant:{tmp_path / 'c.json'}", spec, False, False))
    for k in ("success", "steps", "return", "distance_m", "estimates_deg"):
        assert by_schedule[k] == by_constant[k], k
    assert by_schedule["gains_mean"] == by_constant["gains_mean"]


def test_the_rule_schedule_is_the_one_line_rule():
    rule = SchedulePolicy.load("models/contenders/rule_T2.json")
    constant = json.loads(open("models/contenders/constant.json").read())["action"]
    np.testing.assert_allclose(rule.action_at([1.2]), constant, atol=1e-6)
    np.testing.assert_allclose(rule.action_at([1.99]), constant, atol=1e-6)
    np.testing.assert_allclose(rule.action_at([2.5]), 0.0)
    two = SchedulePolicy(["step_period_s", "slope_estimate_deg"], [[1.0, 3.0], [-10.0, 10.0]],
                         [[0] * 6, [1] * 6, [0.5] * 6, [-1] * 6])
    np.testing.assert_allclose(two.action_at([2.0, 0.0]), 0.125)  # bilinear at the centre
    with pytest.raises(ValueError, match="unknown schedule input"):
        SchedulePolicy(["payload_kg"], [[0, 1]], [[0] * 6] * 2)  # the truth is not an input


def test_suite_env_replays_the_episodes_in_order_and_rewinds():
    specs = stratified_suite("val")[:3]
    env = SuiteEnv(gym.make("BipedSlope-v0", course_steps=14), specs)
    got = []
    for _ in range(4):
        _, info = env.reset(seed=123)  # the seed asked for is ignored: the suite's own is used
        got.append((tuple(info["terrain"]), info["conditions"]["step_period_s"]))
    env.rewind()
    _, info = env.reset()
    want = [(s.terrain.segments, s.conditions["step_period_s"]) for s in specs]
    assert got == [*want, want[0]] and (tuple(info["terrain"]), info["conditions"][
        "step_period_s"]) == want[0]
    env.close()


def test_training_draws_every_kind_of_cell_but_never_an_episode_of_a_fixed_suite():
    from biped_slope_env.benchmark.stratified import COURSE_STEPS
    from biped_slope_env.benchmark.suite_env import StratifiedTrainEnv

    env = StratifiedTrainEnv(gym.make("BipedSlope-v0", course_steps=COURSE_STEPS))
    seen, drawn = set(), set()
    env.reset(seed=0)
    for _ in range(300):
        _, info = env.reset()
        seen.add(info["episode_cell"].split("|")[0])
        drawn.add((tuple(info["terrain"]), info["conditions"]["step_period_s"],
                   info["conditions"]["payload_kg"]))
    assert seen == {*FAMILIES, CHANGE}  # no patch course unless asked for
    fixed = {(s.terrain.segments, s.conditions["step_period_s"], s.conditions["payload_kg"])
             for s in stratified_suite("val") + stratified_suite("val_changing")
             + stratified_suite("dev") + stratified_suite("dev2") + suite("final", 1)}
    assert not drawn & fixed
    env.close()


def test_training_can_draw_the_fast_gaits_more_often_without_changing_the_default_draws():
    """``t_band_weights`` sets the odds of the static cells' T band (an ``env_wrapper``
    argument); without it the draws are the random numbers they always were, and bad weights are a
    one-line error."""
    import collections

    from biped_slope_env.benchmark.stratified import T_BANDS_S, cells, draw_cell, draw_episode

    rng, n = np.random.default_rng(3), 4000
    bands = collections.Counter(draw_episode(rng, 0.0, 0.0, (0.5, 0.35, 0.15)).cell.split("|")[1]
                                for _ in range(n))
    for band, p in zip(T_BANDS_S, (0.5, 0.35, 0.15), strict=True):
        assert abs(bands[band] / n - p) < 0.03, (band, bands)
    fast = draw_episode(np.random.default_rng(4), 0.0, 0.0, (1, 0, 0))
    assert 1.0 <= fast.conditions["step_period_s"] <= 1.6
    # the default: one integer for the cell, then the cell's own draw, as before the option
    rng, ref = np.random.default_rng(5), np.random.default_rng(5)
    grid = [c for c in cells() if "|" in c]
    for _ in range(5):
        ref.random()  # the change-course coin
        assert draw_episode(rng, 0.0) == draw_cell(grid[int(ref.integers(len(grid)))], ref)
    for bad in ((1, 1), (1, -1, 1), (0, 0, 0), (1, float("nan"), 1)):
        with pytest.raises(ValueError, match="t_band_weights"):
            draw_episode(np.random.default_rng(0), 0.0, 0.0, bad)
    # the training wrapper passes the odds on (a config's env_wrapper arguments reach the draw)
    from biped_slope_env.benchmark.stratified import COURSE_STEPS
    from biped_slope_env.benchmark.suite_env import StratifiedTrainEnv

    env = StratifiedTrainEnv(gym.make("BipedSlope-v0", course_steps=COURSE_STEPS),
                             change_fraction=0.0, t_band_weights=(1, 0, 0))
    env.reset(seed=0)
    assert {env.reset()[1]["episode_cell"].split("|")[1] for _ in range(20)} == {"T1.0-1.6"}
    env.close()


@pytest.mark.parametrize("folder, recorded_as", [
    ("models/ppo", "ppo:residual_change_s2/best_model"),
    ("models/sac", "sac:s2/best_model"),
])
@pytest.mark.slow
def test_a_shipped_policy_walks_val_as_recorded(folder, recorded_as):
    """A shipped learned policy (``models/ppo``; ``models/sac``, a link to its seed's folder),
    loaded as ``evaluate.py`` loads it (its statistics, its base gains and its observation
    settings), walks eight of ``val``'s episodes spread over it (changing courses among them)
    exactly as its recorded outcomes say (``docs/data/outcomes.json``, the episodes the docs'
    tables count): the shipped files are the policy the docs report."""
    recorded = {r["seed"]: r for r in json.loads(open("docs/data/outcomes.json").read())
                if r["policy"] == recorded_as and r["slope_set"] == "val"}
    val = stratified_suite("val")
    assert len(recorded) == len(val) == 150
    spread = eval_subset(val, 43)  # three of its falls, five of its walks
    subset = [s for s in val if not recorded[s.seed]["success"]][::6][:3] + \
        [s for s in spread if s.cell in ("change", "patch") and recorded[s.seed]["success"]][:2] \
        + [s for s in spread if s.cell not in ("change", "patch")
           and recorded[s.seed]["success"]][::10][:3]
    walked = [run_job((folder, spec, False, False)) for spec in subset]
    assert [(w["success"], w["steps"]) for w in walked] == \
        [(recorded[s.seed]["success"], recorded[s.seed]["steps"]) for s in subset]
    assert [w["success"] for w in walked] == [False] * 3 + [True] * 5


def test_the_kept_heldout_outcomes_are_the_ledgers_walks():
    """Every complete walk in the held-out ledger has its outcomes kept, one row per walk of
    the suite, on exactly the suite's episodes, with the ledger's success count; no policy is
    kept that the ledger does not list, and none twice."""
    from agents.harness.ledger import outcomes_path, read_ledger
    from biped_slope_env.benchmark.stratified import heldout_suite

    ledger = "ledger/heldout_walks.json"
    walks = [w for w in read_ledger(ledger) if w["status"] == "complete"]
    rows = json.loads(outcomes_path(ledger).read_text())
    assert [w["policy"] for w in walks] == list(dict.fromkeys(r["policy"] for r in rows))
    suite = sorted((s.seed, s.group) for s in heldout_suite())
    for w in walks:
        mine = [r for r in rows if r["policy"] == w["policy"]]
        assert sorted((r["seed"], r["group"]) for r in mine) == suite
        assert (len(mine), sum(r["success"] for r in mine)) == (w["episodes"], w["successes"])


def test_the_final_suites_out_of_distribution_part_is_beyond_every_training_draw():
    """Every episode of the part beyond the training ranges, every nuisance variant included,
    lies beyond them (``final.beyond_training``), and no training draw does: the stratified
    train role's generations and the learners' draws with every option the shipped configs
    use (changing courses of either design, patches, band weights)."""
    import numpy as np

    from biped_slope_env.benchmark.final import OOD, OOD_KINDS, beyond_training, ood_suite
    from biped_slope_env.benchmark.stratified import T_BANDS_S, draw_episode, stratified_suite

    ood = ood_suite()
    assert len(ood) == len(OOD_KINDS) * len(T_BANDS_S) * OOD["per_cell"] * OOD["variants"]
    assert all(beyond_training(s) for s in ood)
    training = [s for g in range(40) for s in stratified_suite("train", generation=g)]
    rng = np.random.default_rng(0)
    for options in ({}, {"change_fraction": 0.4, "patch_fraction": 0.15},
                    {"change_fraction": 0.25, "patch_fraction": 0.15, "design": 2},
                    {"t_band_weights": (3.0, 1.0, 1.0)}):
        training += [draw_episode(rng, **options) for _ in range(3000)]
    assert [s for s in training if beyond_training(s)] == []


def test_the_selection_suite_weights_the_bands_where_seeds_differ():
    """``select`` holds 8 episodes in each fast-gait cell and each slow loaded steep, multi and
    ridge cell, 2 elsewhere, 24 change and 24 patch courses, each as 2 variants; the power it
    states for a 0.1 drop is highest at the fast gaits."""
    from biped_slope_env.benchmark.stratified import SELECT, select_power, select_suite

    specs = select_suite()
    groups = Counter(s.group for s in specs)
    assert set(groups.values()) == {SELECT["variants"]}
    per_cell = Counter(s.cell for s in specs[::SELECT["variants"]])
    for cell, n in per_cell.items():
        if "T1.0-1.6" in cell or cell in SELECT["slow_loaded"]:
            assert n == 8, cell
        elif cell in ("change", "patch"):
            assert n == 24
        else:
            assert n == 2, cell
    power = select_power()
    assert max(power, key=power.get).startswith("fast") and power["fast gaits (T 1.0-1.6 s)"] > 0.8
