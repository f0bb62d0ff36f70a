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
