"""sweep.py: a tiny two-trial sweep on Ray Tune, locally, gathered into one table."""

import pathlib

import pytest

pytest.importorskip("ray")

import sweep  # noqa: E402
from agents.training import sweep as sweep_lib  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_seeds_and_grid_make_one_trial_each():
    planned = sweep_lib.trials(sweep_lib.parse_seeds("0-1"),
                               sweep_lib.parse_grid(["gamma=0.95,0.99"]))
    assert [t["trial"] for t in planned] == ["gamma=0.95_s0", "gamma=0.95_s1", "gamma=0.99_s0",
                                             "gamma=0.99_s1"]
    with pytest.raises(ValueError, match="--seeds"):
        sweep_lib.parse_seeds("zero")


def test_every_trial_selects_on_the_sweeps_eval_sets():
    args = sweep.parse_args(["--out", "x", "--eval-set", "val", "--eval-set", "val_changing",
                             "--eval-episodes", "43"])
    from agents.training.run import TrainArgs
    from agents.training.sweep import SweepArgs, trial_train_args

    shared = trial_train_args(SweepArgs(out=args.out, eval_sets=args.eval_set,
                                        eval_episodes=args.eval_episodes))
    assert shared == {"eval_episodes": 43, "eval_sets": ["val", "val_changing"]}
    assert TrainArgs(out="y", **shared).eval_sets == ["val", "val_changing"]


def test_a_stopped_trial_reports_the_steps_of_its_latest_checkpoint(tmp_path):
    """An interrupted trial has no summary.json yet: its row says what its checkpoints hold
    (what ``--resume`` continues from), not 0."""
    from agents.training.sweep import trial_row

    (tmp_path / "checkpoints").mkdir()
    for n in (3000, 6000):
        (tmp_path / "checkpoints" / f"model_{n}_steps.zip").write_bytes(b"")
    (tmp_path / "checkpoints" / "model_vecnormalize_9000_steps.pkl").write_bytes(b"")
    row = trial_row({"trial": "s2", "seed": 2, "overrides": {}}, tmp_path)
    assert row["timesteps"] == 6000


