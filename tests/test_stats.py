"""The benchmark's statistics on cases whose answers are known."""

import json
import math

import numpy as np
import pytest

from biped_slope_env.benchmark.stats import (
    holm,
    paired_bootstrap_ci,
    stratified_bootstrap_ci,
    wilson_interval,
)


def test_bootstrap_of_a_success_rate_matches_the_binomial_interval():
    values = np.array([1] * 200 + [0] * 200)
    mean, lo, hi = stratified_bootstrap_ci(values, n_boot=20_000, seed=1)
    half = 1.96 * math.sqrt(0.25 / 400)  # 0.049
    assert mean == 0.5
    assert lo == pytest.approx(0.5 - half, abs=0.005) and hi == pytest.approx(0.5 + half, abs=0.005)
    w_lo, w_hi = wilson_interval(200, 400)
    assert lo == pytest.approx(w_lo, abs=0.006) and hi == pytest.approx(w_hi, abs=0.006)


def test_stratification_keeps_each_cells_size():
    """Two cells, one always succeeding, one never: the stratified interval is exactly 0.5,
    where resampling the pooled episodes would wander (the cells' sizes would vary)."""
    values = [1] * 10 + [0] * 10
    strata = ["up"] * 10 + ["down"] * 10
    assert stratified_bootstrap_ci(values, strata) == (0.5, 0.5, 0.5)
    _, lo, hi = stratified_bootstrap_ci(values)
    assert lo < 0.35 and hi > 0.65
    assert stratified_bootstrap_ci([1, 1, 1]) == (1.0, 1.0, 1.0)


def test_paired_bootstrap_sees_a_difference_on_the_same_episodes():
    rng = np.random.default_rng(0)
    base = rng.integers(0, 2, 300)
    better = base.copy()
    better[np.flatnonzero(base == 0)[:30]] = 1  # wins 30 episodes, loses none
    d, lo, hi = paired_bootstrap_ci(better, base)
    assert d == pytest.approx(0.1) and lo > 0.0 and hi < 0.2
    assert paired_bootstrap_ci(base, base) == (0.0, 0.0, 0.0)


def test_holm_on_a_textbook_case():
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert holm([0.5]) == [0.5] and holm([0.9, 0.8]) == [1.0, 1.0]  # capped at 1
    assert holm([0.02, 0.03]) == pytest.approx([0.04, 0.04])  # monotone in the sorted order


def test_rliable_summary_of_seeds_on_a_known_case():
    """Two learned runs that each win every cell against a contender that loses every cell:
    probability of improvement 1, and the IQMs are the cell scores."""
    pytest.importorskip("rliable")
    from agents.analysis.seeds_summary import summarise

    cells = 8
    scores = {"ppo:s0": np.full((1, cells), 1.0), "ppo:s1": np.full((1, cells), 0.8),
              "contender": np.full((1, cells), 0.2)}
    out = summarise({**scores, "ppo_other:s0": np.zeros((1, cells))}, "ppo:", reps=200,
                    ignore=("ppo_other:",))  # another configuration's run: left out
    assert out["runs"] == ["ppo:s0", "ppo:s1"] and "ppo_other:s0" not in out["iqm"]
    assert out["probability_of_improvement"]["contender"][0] == pytest.approx(1.0)
    assert out["iqm"]["contender"][0] == pytest.approx(0.2)
    assert 0.8 <= out["iqm"]["learned"][0] <= 1.0


def test_cell_table_sums_each_stratum_and_keeps_the_change_courses_apart():
    from biped_slope_env.benchmark.report import cell_table

    cells = {"a|x|p": [1, 2], "a|y|p": [2, 3], "b|x|p": [0, 1], "change": [1, 4]}
    text = cell_table([{"slope_set": "dev", "policy": "P", "cells": cells}])
    for line in ("| a | 3/5 |", "| b | 0/1 |", "| x | 1/3 |", "| y | 2/3 |", "| p | 3/6 |",
                 "| change | 1/4 |", r"| a\|y\|p | 2/3 |"):  # escaped: one Markdown column
        assert line in text, line


def test_oracle_comparison_joins_episodes_and_measures_the_headroom_recovered():
    """A known case: 8 episodes in two cells; the oracle wins 6, the single constant 2, so the
    headroom is 0.5; a policy winning 4 recovers half of it, and one on the change cell is
    counted there."""
    from agents.search.oracle import compare

    cells = ["a"] * 4 + ["change"] * 4
    oracle = [1, 1, 1, 1, 1, 1, 0, 0]
    single = [1, 1, 0, 0, 0, 0, 0, 0]
    policy = [1, 1, 1, 0, 1, 0, 0, 0]
    recs = [dict(cell=c, seed=i, oracle=bool(o), single=bool(s))
            for i, (c, o, s) in enumerate(zip(cells, oracle, single, strict=True))]
    episodes = [dict(policy="p", cell=c, seed=i, success=bool(v))
                for i, (c, v) in enumerate(zip(cells, policy, strict=True))][::-1]  # any order
    out = compare({"records": recs}, episodes)
    assert out["headroom"] == 0.5 and out["single"] == 0.25
    row = out["policies"]["p"]
    assert row["success"] == 0.5 and row["headroom_recovered"] == 0.5
    assert row["diff"][0] == -0.25 and row["change"] == [1, 2, 4]
    with pytest.raises(ValueError, match="not the oracle's episodes"):
        compare({"records": recs}, episodes[1:])


def test_oracle_round_three_leaves_the_single_constant_only_for_a_better_one():
    """Round 3's pick: a tie on successes goes to the single constant, whatever the returns
    (the first oracle's ties, broken by return, picked noise); one more success wins."""
    import numpy as np

    from agents.search.oracle import final_pick

    def rows(ok, ret):
        return np.array([[o, ret] for o in ok], dtype=float)

    scores = {"other": rows([1] * 24, 200.0), "single": rows([1] * 24, 100.0)}
    assert final_pick(scores, "single") == "single"
    scores["single"][0, 0] = 0.0
    assert final_pick(scores, "single") == "other"
    scores["third"] = rows([1] * 23 + [0], 300.0)
    assert final_pick(scores, "single") == "other"


def test_an_oracle_search_is_extended_by_a_third_round_but_not_mixed_with_other_settings():
    from agents.search.oracle import extends

    two = dict(members={"a": [0.0] * 6}, round1=3, round2=8, keep=3, perturb=3, sigma=0.3)
    three = dict(two, round3=16, margin=0, single=[0.5] * 6)
    assert extends(two, two) and extends(two, three) and extends(three, three)
    assert not extends(two, dict(two, round2=10))
    assert not extends(three, two)  # a third round is not silently dropped
    assert not extends(three, dict(three, round3=24))


def test_oracle_round_three_finalists_are_the_round_two_leaders_and_the_single_constant():
    from agents.search.oracle import SINGLE, finalists

    single = [0.5] * 6
    saved = {"round2": {"c": {"a": [[1, 9.0]] * 8, "b": [[1, 1.0]] * 8,
                              "s": [[1, 0.0]] * 7 + [[0, 0.0]]}},
             "round2_candidates": {"c": {"a": [0.1] * 6, "b": [0.2] * 6, "s": single}}}
    assert list(finalists("c", saved, 0, single)) == ["a", "b", "s"]  # kept under its name
    assert list(finalists("c", saved, 1, single)) == ["a", "b", "s"]
    saved["round2_candidates"]["c"]["s"] = [0.3] * 6  # round 1 had dropped the single one
    fin = finalists("c", saved, 0, single)
    assert list(fin) == ["a", "b", SINGLE] and fin[SINGLE] == single


def test_goal_check_on_a_known_case():
    """Two cells of 5 episodes and 5 change courses: the policy wins every 'a' episode that a
    contender loses, loses cell 'b' 0/5 against 5/5, and beats the oracle on the change
    courses 4/5 to 0/5."""
    from agents.analysis.goals import check

    cells = ["a"] * 5 + ["b"] * 5 + ["change"] * 5
    pol = [1, 1, 1, 1, 1] + [0] * 5 + [1, 1, 1, 1, 0]
    con = [0, 0, 0, 0, 0] + [1] * 5 + [0] * 5
    orc = [1] * 5 + [1] * 5 + [0] * 5
    single = [0] * 15
    recs = [dict(cell=c, seed=i, oracle=bool(o), single=bool(s))
            for i, (c, o, s) in enumerate(zip(cells, orc, single, strict=True))]
    eps = [dict(policy=n, cell=c, seed=i, success=bool(v))
           for n, vals in (("P", pol), ("C", con), ("ppo:other", pol))
           for i, (c, v) in enumerate(zip(cells, vals, strict=True))]
    r = check(eps, "P", {"records": recs})
    assert set(r["contenders"]) == {"C"}  # the other learned run is not a contender
    assert r["contenders"]["C"]["diff"][0] == pytest.approx(4 / 15)
    assert [x["cell"] for x in r["cell_losses"]["C"]] == ["b"]
    assert r["headroom"]["recovered"] == pytest.approx((9 / 15) / (10 / 15))
    # at least half the headroom <=> policy - (single + oracle) / 2 >= 0, paired per episode:
    # 9/15 - (0 + 10/15) / 2 = 4/15; cells a and b cancel in every resample, change keeps it > 0
    half = r["headroom"]["half_margin"]
    assert half[0] == pytest.approx(4 / 15) and half[1] > 0
    assert r["changing_vs_oracle"]["policy"] == 4 and r["changing_vs_oracle"]["diff"][1] > 0
    x = r["changing_vs_contenders"]["C"]
    assert (x["policy"], x["contender"], x["n"]) == (4, 0, 5) and x["diff"][1] > 0
    # 4 of the 5 change courses are discordant
    assert x["detectable"] == pytest.approx(1.96 * (0.8 / (5 + 1.96 ** 2)) ** 0.5)
    # without the oracle: goals 1-2 on the policy's own episodes, the same numbers
    bare = check(eps, "P", None)
    assert bare["contenders"] == r["contenders"] and bare["cell_losses"] == r["cell_losses"]
    assert bare["headroom"] is None and bare["changing_vs_oracle"] is None


def test_the_detectable_difference_is_where_the_paired_interval_reaches_zero():
    """At d = detectable_difference(p, n) the normal interval of a paired difference with
    discordance p on n episodes has its lower end at zero; the bootstrap's agrees on a known
    case: 60 episodes, 8 won and 2 lost (d = 0.1, discordance 1/6)."""
    from biped_slope_env.benchmark.stats import detectable_difference, paired_bootstrap_ci

    p, n = 0.17, 60
    d = detectable_difference(p, n)
    assert d - 1.96 * ((p - d * d) / n) ** 0.5 == pytest.approx(0.0, abs=1e-12)
    assert d == pytest.approx(0.101, abs=5e-4)  # dev's 60 changing courses: 6 courses
    assert detectable_difference(p, 4 * n) < d / 1.9  # four times the courses, about half
    a = np.array([1] * 8 + [0] * 2 + [1] * 40 + [0] * 10)
    b = np.array([0] * 8 + [1] * 2 + [1] * 40 + [0] * 10)
    assert detectable_difference(10 / 60, 60) == pytest.approx(0.1, abs=0.002)
    assert abs(paired_bootstrap_ci(a, b)[1]) < 0.02  # the bootstrap's lower end is near zero
    with pytest.raises(ValueError, match="discordance"):
        detectable_difference(1.5, 60)




def test_merging_two_runs_episodes_pairs_them_as_one_run_would(tmp_path):
    from biped_slope_env.benchmark.merge import merge_rows
    from biped_slope_env.benchmark.stats import METRICS

    cells = ["a"] * 6 + ["change"] * 6
    ok = {"old": [1, 1, 1, 0, 0, 0] + [1, 0, 0, 0, 0, 0],
          "new": [1, 1, 1, 1, 1, 0] + [1, 1, 1, 0, 0, 0]}

    def run(name):
        return [dict(policy=name, slope_set="heldout", cell=c, seed=i, success=bool(v),
                     gains_mean={"k1": 1.0}, **dict.fromkeys(METRICS, float(v)))
                for i, (c, v) in enumerate(zip(cells, ok[name], strict=True))]

    rows, episodes = merge_rows([run("old"), run("new")], first="new")
    assert [r["policy"] for r in rows] == ["new", "old"] and len(episodes) == 24
    new = rows[0]
    assert new["success_rate"] == 8 / 12 and new["cells"] == {"a": [5, 6], "change": [3, 6]}
    vs_old = new["paired"]["old"]
    assert (vs_old["wins"], vs_old["losses"]) == (4, 0) and vs_old["diff"] == pytest.approx(4 / 12)
    with pytest.raises(ValueError, match="in two of the files"):
        merge_rows([run("old"), run("old")])
    from biped_slope_env.benchmark.merge import read_episodes

    path = tmp_path / "episodes.json"
    path.write_text(json.dumps(run("old")))
    with pytest.raises(ValueError, match="in two of the files"):  # one file given twice
        read_episodes([path, path])
    with pytest.raises(ValueError, match="not among the files' policies"):
        merge_rows([run("old")], first="nope")
    shifted = [dict(e, seed=e["seed"] + 100) for e in run("new")]
    with pytest.raises(ValueError, match="same episodes"):
        merge_rows([run("old"), shifted])


def test_a_recorded_oracle_pick_is_rebuilt_from_its_name(tmp_path):
    """``resolve_pick`` gives a pool member, the single constant, or the K-th perturbation of a
    member exactly as round 2 drew it (``perturbations``, seeded by the cell); ``recorded_picks``
    refuses names outside the pool and a file whose cells are not the stratified ones."""
    from agents.search.oracle import SINGLE, perturbations, recorded_picks, resolve_pick
    from biped_slope_env.benchmark.stratified import cells

    members = {"hand-tuned": [0.0] * 6, "c": [0.5, -0.5, 0.2, 0.9, -1.0, 0.0]}
    single = [0.1] * 6
    three = perturbations(members["c"], 7, 3, 0.3)
    assert resolve_pick("c+perturb2", 7, members, single, 0.3) == three[2]
    assert resolve_pick("c+perturb0", 7, members, single, 0.3) == three[0] != three[1]
    assert perturbations(members["c"], 8, 1, 0.3)[0] != three[0]  # another cell, other draws
    assert all(-1 <= v <= 1 for x in three for v in x)
    assert resolve_pick("c", 7, members, single, 0.3) == members["c"]
    assert resolve_pick(SINGLE, 7, members, single, 0.3) == single
    with pytest.raises(ValueError, match="not in the pool"):
        resolve_pick("d+perturb1", 7, members, single, 0.3)
    names = cells()
    f = tmp_path / "picks.json"
    f.write_text(json.dumps(dict(search_episodes=10, cells={
        c: dict(name="c+perturb1" if i == 3 else "hand-tuned", successes=2, n=3)
        for i, c in enumerate(names)})))
    picks, n = recorded_picks(str(f), members, single, 0.3)
    assert n == 10 and picks[names[3]]["action"] == perturbations(members["c"], 3, 2, 0.3)[1]
    f.write_text(json.dumps(dict(search_episodes=10, cells={names[0]: dict(
        name="c", successes=1, n=1)})))
    with pytest.raises(ValueError, match="not the stratified"):
        recorded_picks(str(f), members, single, 0.3)


def test_two_oracle_pool_files_with_one_name_are_an_error(tmp_path):
    """A pool member is named by its file's stem; a second file of that stem used to replace
    the first silently (both recorded oracles lost ``models/constant.json`` that way)."""
    from agents.search.oracle import pool_members

    for d in ("a", "b"):
        (tmp_path / d).mkdir()
        (tmp_path / d / "constant.json").write_text(json.dumps(dict(action=[0.1] * 6)))
    one = pool_members([str(tmp_path / "a" / "constant.json")], [])
    assert list(one) == ["hand-tuned", "constant"]
    with pytest.raises(ValueError, match="a second pool file named 'constant'"):
        pool_members([str(tmp_path / d / "constant.json") for d in ("a", "b")], [])


def test_an_oracle_known_by_counts_in_some_cells_widens_its_intervals_over_every_placement():
    """A rebuilt pick that may not be the original keeps its recorded count (``unsure``): a
    cell of 3 with 1 success recorded becomes 3 placements, all with the oracle's mean, and
    the goal-3 interval is the widest over them; an all-success cell is known outright."""
    from agents.analysis.goals import check
    from agents.search.oracle import completions, recorded_outcomes

    cells = ["a"] * 3 + ["b"] * 3 + ["c"] * 3
    walked = [1, 1, 1, 1, 1, 0, 0, 0, 0]  # what the rebuilt picks walked
    result = dict(
        cells={"a": dict(pick="u+perturb1", n=3, oracle=3, single=0),
               "b": dict(pick="s", n=3, oracle=2, single=2),
               "c": dict(pick="u", n=3, oracle=0, single=0)},
        records=[dict(cell=c, seed=i, oracle=bool(o), single=c == "b" and i < 5)
                         for i, (c, o) in enumerate(zip(cells, walked, strict=True))])
    rec = dict(unsure=["u"], cells={"a": dict(on_suite=1), "b": dict(on_suite=2),
                                    "c": dict(on_suite=3)})
    recorded_outcomes(result, rec, "picks.json")
    assert result["ambiguous_cells"] == {"a": 1} and result["unreproduced_cells"] == []
    assert result["cells"]["a"]["walked"] == 3 and result["cells"]["c"]["oracle"] == 3
    assert [r["oracle"] for r in result["records"]][6:] == [True] * 3  # c: all walked
    orcs = completions(result)
    assert len(orcs) == 3 and {tuple(o[:3]) for o in orcs} == {(1, 0, 0), (0, 1, 0), (0, 0, 1)}
    assert all(o.sum() == 6 for o in orcs)
    eps = [dict(policy="P", cell=c, seed=i, success=i in (0, 3, 4, 6, 7, 8))
           for i, c in enumerate(cells)]
    h = check(eps, "P", result)["headroom"]
    assert h["completions"] == 3 and h["oracle"] == pytest.approx(6 / 9)
    from biped_slope_env.benchmark.stats import paired_bootstrap_ci

    a = np.array([e["success"] for e in eps], dtype=float)
    single = np.array([r["single"] for r in result["records"]], dtype=float)
    each = [paired_bootstrap_ci(a, (single + o) / 2, cells) for o in orcs]
    assert h["half_margin"] == pytest.approx((each[0][0], min(x[1] for x in each),
                                              max(x[2] for x in each)))
    assert len({x[1] for x in each}) > 1  # the placements do differ
    from agents.analysis.goals import markdown

    assert "widest over 3 placements" in markdown(check(eps, "P", result))


def _benchmark(name: str):
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod






def test_nuisance_variants_are_scored_together_as_one_success_probability():
    """Two variants per episode: a group's score is the fraction walked; the sign test and the
    intervals count groups, not walks (variants of one episode are not independent)."""
    from biped_slope_env.benchmark.report import add_paired
    from biped_slope_env.benchmark.stats import paired_success, unit_scores

    def run(name, ok):
        return [dict(policy=name, cell=c, group=f"{c}#{i // 2}", seed=i, success=bool(v))
                for i, (c, v) in enumerate(zip(["a"] * 8 + ["b"] * 4, ok, strict=True))]

    a = run("A", [1, 1, 1, 0, 0, 0, 1, 1] + [1, 1, 0, 0])
    b = run("B", [1, 0, 1, 0, 0, 0, 0, 0] + [1, 1, 0, 0])
    scores, cells, keys = unit_scores(a)
    assert scores.tolist() == [1.0, 0.5, 0.0, 1.0, 1.0, 0.0] and cells == list("aaaabb")
    assert keys == ["a#0", "a#1", "a#2", "a#3", "b#4", "b#5"]
    # two groups won (walks would count three), none lost
    assert paired_success(a, b) == {"wins": 2, "losses": 0, "p_value": 0.5}
    rows = [dict(policy="A", slope_set="s", records=a), dict(policy="B", slope_set="s",
                                                             records=b)]
    add_paired(rows)
    assert rows[0]["paired"]["B"]["diff"] == pytest.approx((0.5 + 1.0) / 6)
    assert rows[0]["cells"] == {"a": [5, 8], "b": [2, 4]}  # the per-cell table counts walks
    assert unit_scores([dict(seed=1, success=True)])[1] is None  # no cells: no strata
