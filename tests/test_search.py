"""The contenders' searches: what they search over, and how they draw."""

from __future__ import annotations

import numpy as np
import pytest

from agents.search import cmaes


def test_a_context_schedule_with_no_linear_terms_is_the_constant_everywhere():
    action = np.array([0.9, -0.7, -0.1, -0.45, 0.7, -0.5])
    x = cmaes.start_vector("context", action)
    assert x.shape == (cmaes.dims("context"),)
    policy = cmaes.make_policy("context", x, estimator=[0.0] * 8 + [2.5])
    for t in (0.8, 1.3, 2.0, 2.9, 4.0):
        for load in (-3.0, 0.0, 2.5, 5.0, 9.0):
            for slope in (-20.0, -4.0, 0.0, 12.0):
                assert np.allclose(policy.action_at([t, load, slope]), action, atol=1e-6)


def test_a_context_schedule_is_exactly_its_knots_plus_its_linear_terms_inside_the_grid():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.uniform(-0.3, 0.3, 18), rng.uniform(-0.4, 0.4, 12)])
    policy = cmaes.make_policy("context", x, estimator=[0.0] * 9)
    level = x[:18].reshape(3, 6)
    for t, load, slope in ((1.5, 1.0, -4.0), (2.0, 2.5, 0.0), (2.7, 4.5, 8.0)):
        i = 0 if t < 2.0 else 1
        u = (t - cmaes.T_KNOTS_S[i]) / 1.0
        want = (1 - u) * level[i] + u * level[i + 1] + (load / 5.0 - 0.5) * x[18:24] \
            + (slope / 20.0) * x[24:30]
        assert np.allclose(policy.action_at([t, load, slope]), want, atol=1e-6)


def test_every_generation_draws_fresh_episodes_and_every_candidate_meets_the_same():
    a, b = cmaes.generation_draw(0, 0, 10), cmaes.generation_draw(0, 1, 10)
    assert a == cmaes.generation_draw(0, 0, 10)  # a generation's draw is fixed: resumable
    assert not {s.seed for s in a} & {s.seed for s in b}
    cells = {s.cell for g in range(20) for s in cmaes.generation_draw(0, g, 10)}
    assert {"change", "patch"} <= cells and len(cells) > 20


def test_the_budget_is_shared_by_the_restarts_and_each_restart_doubles_the_population(
        monkeypatch):
    pytest.importorskip("cma")
    seen = []

    def fake_score(kind, cands, estimator, specs, workers, address):
        seen.append(len(cands))
        x = np.asarray(cands)
        return np.column_stack([1.0 - np.abs(x).mean(axis=1), np.zeros(len(cands))])

    monkeypatch.setattr(cmaes, "score", fake_score)
    search = cmaes.Search("constant", np.zeros(6), 0.3, 0, budget=600, restarts=2, seed=0)
    while not search.done():
        search.step(5, None, 1, None)
    sizes = sorted(set(seen))
    assert sizes == [9, 18, 36] and search.run == 2  # pycma's 4 + 3 ln 6, doubled twice
    assert 600 <= search.used < 600 + 36 * 5
    assert len(search.finalists) == 6  # each run's final mean and its best late candidate


def test_the_cell_oracle_searches_each_cell_on_its_own_fresh_draws_and_resumes(
        monkeypatch, tmp_path):
    """A synthetic fitness whose best action differs by cell: each cell's search walks only
    that cell's draws, new each generation, and picks near its own optimum; a finished cell is
    not searched again; --walk pairs every suite episode with its cell's pick."""
    pytest.importorskip("cma")
    import json

    from agents.search import cell_oracle
    from biped_slope_env.benchmark import stratified

    best = {"change": 0.5, "patch": -0.5}
    seen: list[tuple[str, tuple]] = []

    def fake_score(kind, cands, estimator, specs, workers, address):
        cell = {s.cell for s in specs}
        assert len(cell) == 1
        seen.append((cell.pop(), tuple(s.seed for s in specs)))
        x = np.asarray(cands)
        return np.column_stack([1.0 - np.abs(x - best[seen[-1][0]]).mean(axis=1),
                                np.zeros(len(cands))])

    monkeypatch.setattr(cmaes, "score", fake_score)
    out = tmp_path / "oracle"
    args = ["--out", str(out), "--budget", "240", "--episodes", "4", "--workers", "1"]
    assert cell_oracle.main([*args, "--cells", "change"]) == 0
    picks = json.loads((out / "picks.json").read_text())
    assert picks["change"]["budget_episodes"] >= 240 and picks["change"]["fresh_draws"]
    assert np.abs(np.array(picks["change"]["action"]) - 0.5).mean() < 0.25  # moved from 0
    draws = [s for c, s in seen if c == "change"]
    assert len(set(draws)) == len(draws)  # fresh every generation, and for the selection
    n_before = len(seen)
    assert cell_oracle.main([*args, "--cells", "change", "patch"]) == 0
    assert {c for c, _ in seen[n_before:]} == {"patch"}  # change was done: not searched again
    picks = json.loads((out / "picks.json").read_text())
    assert np.abs(np.array(picks["patch"]["action"]) + 0.5).mean() < 0.25
    assert not list(out.glob("*.cma.pkl"))

    gains = tmp_path / "single.json"
    gains.write_text(json.dumps({"action": [0.0] * 6}))
    monkeypatch.setattr(cell_oracle, "map_jobs", lambda fn, jobs, *a, **k: [
        (job[1][0] > 0.2, 0.0) for job in jobs])
    suite = stratified.heldout_suite(seed=59_000)
    twin = [s for c in ("change", "patch") for s in [s for s in suite if s.cell == c][:6]]
    from biped_slope_env.benchmark import suites

    monkeypatch.setattr(suites, "suite", lambda name, *a, **k: twin)
    walk = ["--out", str(out), "--walk", "final", "--single", str(gains), "--workers", "1"]
    assert cell_oracle.main([*walk, "--cells", "change"]) == 0
    result = json.loads((out / "oracle_final.json").read_text())
    assert {r["cell"] for r in result["records"]} == {"change"}
    assert result["cells_not_walked"] == ["patch"]  # not asked for yet
    with pytest.raises(SystemExit, match="walked already"):  # final is walked once
        cell_oracle.main([*walk, "--cells", "change"])
    assert cell_oracle.main(walk) == 0  # the rest: patch alone, merged
    result = json.loads((out / "oracle_final.json").read_text())
    assert result["suite"] == "final" and len(result["records"]) == 12
    assert result["cells_not_walked"] == [] and len(result["commands"]) == 2
    assert all(r["group"] for r in result["records"])
    assert all(r["oracle"] == (r["cell"] == "change") and not r["single"]
               for r in result["records"])


def test_distilling_recovers_a_schedule_exactly_and_interpolates_as_a_schedule_does():
    """Actions that are a schedule over the distillation's grid are fitted back to that table
    (the ridge aside), and the fitted table, written as a schedule, acts as the fit says."""
    from agents.analysis.distill import GRID, INPUTS, fit_table, weights
    from agents.policies.schedule import SchedulePolicy

    rng = np.random.default_rng(1)
    corners = int(np.prod([len(g) for g in GRID]))
    truth = rng.uniform(-0.8, 0.8, (corners, 6))
    contexts = np.column_stack([rng.uniform(0.9, 3.1, 3000), rng.uniform(-1.0, 6.0, 3000),
                                rng.uniform(-12.0, 12.0, 3000)])
    actions = np.array([weights(GRID, c) @ truth for c in contexts])
    table = fit_table(contexts, actions, GRID, ridge=1e-9)
    assert np.allclose(table, truth, atol=1e-4)
    schedule = SchedulePolicy(list(INPUTS), GRID, table, load_estimator=[0.0] * 9)
    for c in contexts[:50]:
        assert np.allclose(schedule.action_at(c), weights(GRID, c) @ table, atol=1e-5)
    # a corner no context reaches keeps the mean action (the ridge's pull)
    far = contexts[contexts[:, 0] < 2.0]
    table = fit_table(far, actions[contexts[:, 0] < 2.0], GRID, ridge=1e-3)
    last = np.array(table).reshape(5, 3, 3, 6)[-1]
    assert np.allclose(last, actions[contexts[:, 0] < 2.0].mean(axis=0), atol=1e-6)


def test_a_selector_gives_its_bins_choice_by_t_and_load_estimate(tmp_path):
    """The selector acts as the gain set its file names for the controller's T band and load
    estimate (light or heavy), nothing else."""
    import json

    import numpy as np

    from agents.policies import load_policy
    from agents.policies.schedule import LoadEstimator
    from biped_slope_env.observation import STEP_OBS_SIZE, observation_field

    for name, a in (("a", 0.1), ("b", -0.2), ("c", 0.3)):
        (tmp_path / f"{name}.json").write_text(json.dumps({"action": [a] * 6}))
    spec = {n: f"constant:{tmp_path / n}.json" for n in "abc"}
    one = LoadEstimator.FEATURES.index("one")
    for load, heavy in ((1.0, False), (3.0, True)):
        weights = [0.0] * len(LoadEstimator.FEATURES)
        weights[one] = load  # an estimate of ``load`` kg whatever the step
        path = tmp_path / f"selector_{load}.json"
        path.write_text(json.dumps({
            "kind": "selector", "t_edges_s": [1.6, 2.3], "load_edge_kg": 1.75,
            "choices": [[spec["a"], spec["b"]], [spec["b"], spec["c"]], ["baseline", spec["a"]]],
            "load_estimator": {"weights": weights}}))
        selector = load_policy(f"selector:{path}")
        for t, light, loaded in ((1.2, 0.1, -0.2), (2.0, -0.2, 0.3), (2.8, 0.0, 0.1)):
            obs = np.zeros(STEP_OBS_SIZE, np.float32)
            observation_field(obs, "step_period_s")[:] = t
            action, _ = selector.predict(obs)
            assert np.allclose(action, loaded if heavy else light), (t, load)
        assert str(path) in map(str, selector.files)
