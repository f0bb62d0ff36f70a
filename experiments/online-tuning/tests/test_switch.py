"""The load-switch diagnostic (agents/switch.py): it is the constant when both sides agree, and
it switches exactly when the plant picks the load up."""

from dataclasses import replace

import gymnasium as gym
import numpy as np

import biped_slope_env  # noqa: F401
from agents.constant import ConstantPolicy
from agents.switch import EventSwitchPolicy, switch_window
from biped_slope_env.benchmark import run_policy_episode
from biped_slope_env.benchmark.stratified import stratified_suite

BEFORE = np.array([0.5, -0.5, 0.0, 0.3, 0.4, 0.2])
AFTER = np.array([-0.2, 0.1, 0.3, 0.6, -0.4, 0.0])


def _short_change_course():
    spec = stratified_suite("train", 0, 1, generation=910, patch=0)[0]
    cond = {**spec.conditions, "course_steps": 5, "payload_add_step": 2.0, "step_period_s": 1.2}
    return replace(spec, conditions=cond)


def test_the_same_action_on_both_sides_is_the_constant_bit_for_bit():
    spec = _short_change_course()
    c = run_policy_episode(ConstantPolicy(BEFORE), spec)
    s = run_policy_episode(EventSwitchPolicy(BEFORE, BEFORE, 2, 5), spec,
                           env_kwargs=EventSwitchPolicy.env_kwargs)
    assert (c["return"], c["steps"], c["distance_m"]) == (s["return"], s["steps"], s["distance_m"])


def test_it_switches_at_the_decision_where_the_plant_has_the_load():
    spec = _short_change_course()
    policy = EventSwitchPolicy(BEFORE, AFTER, 2, 5)
    env = gym.make("BipedSlope-v0", **{**policy.env_kwargs, **spec.conditions})
    base = env.unwrapped
    obs, _ = env.reset(seed=spec.seed, options={"terrain": spec.terrain})
    payload0 = base.sim.plant.payload_kg
    seen = set()
    for _ in range(2000):
        a, _ = policy.predict(obs)
        loaded = base.sim.plant.payload_kg > payload0 + 1.0
        np.testing.assert_allclose(a, AFTER if loaded else BEFORE, atol=1e-6)
        seen.add(loaded)
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    assert seen == {False, True}  # both sides were walked
    env.close()


def test_the_window_is_the_pickup_on_and_the_steps_on_the_patch():
    spec = _short_change_course()
    assert switch_window(spec) == (2, None)
    patch = stratified_suite("train", 0, 0, generation=912, patch=1)[0]
    cond = {**patch.conditions, "patch_start_m": 0.41, "patch_length_m": 0.35}
    # landings 4..7 put the hip at 0.4-0.7 m: from a step before the patch to its end
    assert switch_window(replace(patch, conditions=cond)) == (4, 8)


def test_resuming_another_search_is_a_one_line_error(tmp_path, capsys):
    import pathlib
    import pickle

    import pytest

    from agents.switch import main

    out = tmp_path / "s.json"
    with open(out.with_suffix(".cma.pkl"), "wb") as f:
        pickle.dump((None, [], {"cell": "change"}), f)
    with pytest.raises(SystemExit) as e:
        start = pathlib.Path(__file__).resolve().parents[1] / "models" / "constant_strat.json"
        main(["--cell", "patch", "--before", str(start), "--out", str(out), "--resume"])
    assert e.value.code == 2
    assert "is a search of {'cell': 'change'}" in capsys.readouterr().err.splitlines()[-1]
