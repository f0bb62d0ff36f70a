"""The benchmark's statistics on cases whose answers are known."""

import json
import math

import numpy as np
import pytest

from agents.harness.stats import (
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
    from agents.harness.report import cell_table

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
    """Bands of 20 episodes: the policy walks every 'flat|T1' episode where contender C falls
    and the hand-tuned gains walk half, loses band 'down|T2' 5/20 against 20/20 to both, and
    beats the oracle on the change courses 18/20 to 4/20; three seeds."""
    from agents.analysis.goals import check
    from agents.harness.stats import one_sided_power

    cells = ["flat|T1|x"] * 20 + ["down|T2|y"] * 20 + ["change"] * 20
    pol = [1] * 20 + [1] * 5 + [0] * 15 + [1] * 18 + [0] * 2
    runs = {"P": pol, "C": [0] * 20 + [1] * 20 + [0] * 20,
            "baseline": [1, 0] * 10 + [1] * 20 + [0] * 20,
            "ppo:other": [0] * 60, "sac:other": [0] * 60, "seed/a": pol,
            "seed/b": [1] * 20 + [1] * 20 + [0] * 20}
    orc = [1] * 40 + [1] * 4 + [0] * 16
    eps = [dict(policy=n, cell=c, seed=i, success=bool(v)) for n, vals in runs.items()
           for i, (c, v) in enumerate(zip(cells, vals, strict=True))]
    recs = [dict(cell=c, seed=i, oracle=bool(o)) for i, (c, o) in enumerate(zip(cells, orc,
                                                                                strict=True))]
    r = check(eps, "P", {"records": recs}, seeds=("seed/",))
    assert set(r["contenders"]) == {"C", "baseline"}  # learned runs (PPO, SAC), seeds are not
    a = r["a"]
    assert a["C"]["diff"] == pytest.approx((20 - 15 + 18) / 60)
    assert a["baseline"]["diff"] == pytest.approx((10 - 15 + 18) / 60)
    assert {a["C"]["level"], a["baseline"]["level"]} == {0.975, 0.95}  # Holm's two steps
    assert a["C"]["significant"] and a["C"]["low"] > 0
    losses = {(x["band"], x["contender"]) for x in r["b_losses"]}
    assert losses == {("down|T2", "C"), ("down|T2", "baseline")} and not r["b_met"]
    flat = next(b for b in r["b_bands"] if b["band"] == "flat|T1")
    assert not flat["loss"] and flat["contender"] == "baseline" and flat["n"] == 20
    # power against a drop of 0.2 on 20 units: Phi(0.2 sqrt(20) / sd - z_0.95), the sd that of
    # the differences (1, 0 alternating: 0.513), at least sqrt(0.2 * 0.8) = 0.4
    sd = np.std([0, 1] * 10, ddof=1)
    assert flat["power"] == pytest.approx(0.5393, abs=1e-3) and sd > 0.4
    assert one_sided_power(20, sd, 0.2) == pytest.approx(flat["power"])
    c = r["c"]
    assert (c["policy"], c["oracle"], c["n"]) == (0.9, 0.2, 20) and c["met"]
    assert c["detectable"] == pytest.approx(1.96 * (14 / 20 / (20 + 1.96 ** 2)) ** 0.5)
    d = r["d"]  # the best contender: the hand-tuned gains (0.5) over C (0.333)
    assert d["best_contender"] == "baseline"
    assert list(d["seeds"].values()) == pytest.approx([43 / 60 - 0.5, 40 / 60 - 0.5])
    assert not d["met"]  # two seeds, fewer than five
    bare = check(eps, "P", None, seeds=())
    assert bare["c"] is None and bare["d"] is None and bare["a"].keys() >= {"C", "baseline"}


def test_the_detectable_difference_is_where_the_paired_interval_reaches_zero():
    """At d = detectable_difference(p, n) the normal interval of a paired difference with
    discordance p on n episodes has its lower end at zero; the bootstrap's agrees on a known
    case: 60 episodes, 8 won and 2 lost (d = 0.1, discordance 1/6)."""
    from agents.harness.stats import detectable_difference, paired_bootstrap_ci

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
    from agents.harness.merge import merge_rows
    from agents.harness.stats import METRICS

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
    from agents.harness.merge import read_episodes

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


def test_an_oracle_known_by_counts_in_some_cells_gives_every_placement_of_them():
    """A rebuilt pick that may not be the original keeps its recorded count (``unsure``): a
    cell of 3 with 1 success recorded becomes 3 placements, all with the oracle's mean; an
    all-success cell is known outright."""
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


def test_nuisance_variants_are_scored_together_as_one_success_probability():
    """Two variants per episode: a group's score is the fraction walked; the sign test and the
    intervals count groups, not walks (variants of one episode are not independent)."""
    from agents.harness.report import add_paired
    from agents.harness.stats import paired_success, unit_scores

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


def test_sample_efficiency_averages_seeds_on_the_evaluations_they_share(tmp_path):
    """Two learners, two seeds each: the mean and range per evaluation, the plateau where the
    mean first comes within 0.02 of its best; runs evaluated elsewhere are an error."""
    from agents.analysis.sample_efficiency import summarise

    def run(name, succ, steps=(3000, 6000, 9000)):
        d = tmp_path / name
        d.mkdir()
        s = np.array([[1.0] * int(round(10 * v)) + [0.0] * (10 - int(round(10 * v)))
                      for v in succ])
        np.savez(d / "evaluations.npz", timesteps=np.array(steps[:len(succ)]), successes=s,
                 results=np.zeros_like(s), ep_lengths=np.zeros_like(s))
        return d

    out = summarise({"A": [run("a0", [0.2, 0.6, 0.7]), run("a1", [0.4, 0.8, 0.7])],
                     "B": [run("b0", [0.5, 0.5]), run("b1", [0.7, 0.5, 0.9])]})
    assert out["A"]["mean"] == pytest.approx([0.3, 0.7, 0.7])
    assert out["A"]["low"] == pytest.approx([0.2, 0.6, 0.7])
    assert out["A"]["decisions_to_plateau"] == 6000
    assert out["B"]["decisions"] == [3000, 6000]  # the evaluations both seeds reached
    with pytest.raises(ValueError, match="other decisions"):
        summarise({"C": [run("c0", [0.5, 0.5]), run("c1", [0.5, 0.5], steps=(2000, 4000))]})
    from agents.analysis.sample_efficiency import main

    main(["--group", "A", str(tmp_path / "a0"), str(tmp_path / "a1"), "--reference", "base",
          "0.55", "--out", str(tmp_path / "se.png")])
    written = json.loads((tmp_path / "se.json").read_text())
    assert written["references"] == {"base": 0.55}
    assert written["groups"]["A"]["mean"] == pytest.approx([0.3, 0.7, 0.7])
    with pytest.raises(SystemExit) as e:  # a success outside [0, 1] is a one-line error
        main(["--group", "A", str(tmp_path / "a0"), "--reference", "base", "55",
              "--out", str(tmp_path / "se2.png")])
    assert e.value.code == 2
