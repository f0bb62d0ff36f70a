

def test_outcome_sensitivity_counts_the_episodes_whose_variants_disagree():
    """``benchmarks/outcome_sensitivity.py``: the nominal outcome is the offset-0 variant's,
    the mean averages the variants, and only episodes with both outcomes are mixed."""
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[1] / "benchmarks" / "outcome_sensitivity.py"
    spec = importlib.util.spec_from_file_location("outcome_sensitivity", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    off = [-0.002, 0.0, 0.002]
    rows = [dict(policy="a", cell="ridge|T1.0-1.6|0-1kg", offsets=off, success=[1, 0, 1]),
            dict(policy="a", cell="flat|T1.0-1.6|0-1kg", offsets=off, success=[1, 1, 1]),
            dict(policy="a", cell="steep|T1.0-1.6|0-1kg", offsets=off, success=[0, 0, 0]),
            dict(policy="b", cell="flat|T1.0-1.6|0-1kg", offsets=off, success=[0, 1, 0])]
    s = mod.summarise(rows)
    assert s["a"] == dict(episodes=3, nominal=1, mean=pytest.approx(5 / 3), mixed=1, rough=2,
                          mixed_rough=1)
    assert s["b"]["nominal"] == 1 and s["b"]["mixed"] == 1 and s["b"]["mixed_rough"] == 0


def test_the_changing_screen_pairs_each_variant_with_its_sibling_and_pools_the_pairs():
    """``benchmarks/changing_screen.py`` on a known case: 4 courses; variant A wins 2 its sibling
    loses and loses none (+0.5), variant B wins 1 and loses 1 (0); pooled, 3 won 1 lost, +0.25."""
    mod = _benchmark("changing_screen")
    cells = ["change", "change", "patch", "patch"]
    ok = {"A": np.array([1, 1, 1, 0.]), "a": np.array([0, 0, 1, 0.]),
          "B": np.array([1, 0, 0, 1.]), "b": np.array([0, 1, 0, 1.])}
    text = mod.screen(ok, cells, [("A", "a"), ("B", "b")])
    assert "4 fresh changing courses (change 2, patch 2)" in text
    assert "| A | 3/4 |" in text and "| b | 2/4 |" in text
    assert "| A − a | 2 / 0 | +0.500" in text and "| B − b | 1 / 1 | +0.000" in text
    assert "| pooled over the 2 pairs | 3 / 1 | +0.250" in text
    # an earlier screen's outcomes are reused only for a policy that walked exactly these courses
    keys = [("change", 1), ("patch", 2)]
    old = [dict(policy="A", cell="patch", seed=2, success=False),
           dict(policy="A", cell="change", seed=1, success=True),
           dict(policy="B", cell="change", seed=1, success=True)]  # B: one course missing
    got = mod.reused([old], ["A", "B", "C"], keys)
    assert list(got) == ["A"] and list(got["A"]) == [1.0, 0.0]


def test_arc_decisions_summary_counts_the_steps_with_an_arc_and_how_long_they_hold():
    """``benchmarks/arc_decisions.py``: a step without an arc has no hold; quantiles and the
    share of the step are over the steps with one."""
    mod = _benchmark("arc_decisions")
    rows = [dict(cell="flat|T1.0-1.6|0-1kg", t_period_s=1.2, arc=True, hold_s=0.1, step_s=1.0),
            dict(cell="flat|T1.0-1.6|0-1kg", t_period_s=1.2, arc=False, hold_s=None, step_s=1.0),
            dict(cell="change", t_period_s=2.5, arc=True, hold_s=0.5, step_s=2.5)]
    text = mod.summarise(rows)
    assert "| all | 3 | 2 (67%) | 300 ms [140, 460] | 50% | 15.0% |" in text
    assert "| flat | 2 | 1 (50%) | 100 ms [100, 100] | 0% | 10.0% |" in text
    assert "| T2.3-3.0 | 1 | 1 (100%) | 500 ms [500, 500] | 100% | 20.0% |" in text
