"""sweep.py: a tiny two-trial sweep on Ray Tune, locally, gathered into one table."""

import pathlib

import pytest

pytest.importorskip("ray")

import sweep  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_seeds_and_grid_make_one_trial_each():
    planned = sweep.trials(sweep.parse_seeds("0-1"), sweep.parse_grid(["gamma=0.95,0.99"]))
    assert [t["trial"] for t in planned] == ["gamma=0.95_s0", "gamma=0.95_s1", "gamma=0.99_s0",
                                             "gamma=0.99_s1"]
    with pytest.raises(ValueError, match="--seeds"):
        sweep.parse_seeds("zero")


def test_every_trial_selects_on_the_sweeps_eval_sets():
    args = sweep.parse_args(["--out", "x", "--eval-set", "val", "--eval-set", "val_changing",
                             "--eval-episodes", "43"])
    flags = sweep.trial_train_args(args)
    assert flags == ["--eval-episodes", "43", "--eval-set", "val", "--eval-set", "val_changing"]
    import train

    assert train.parse_args(["--out", "y", *flags]).eval_set == ["val", "val_changing"]


def test_a_stopped_trial_reports_the_steps_of_its_latest_checkpoint(tmp_path):
    """An interrupted trial has no summary.json yet: its row says what its checkpoints hold
    (what ``--resume`` continues from), not 0."""
    from sweep import trial_row

    (tmp_path / "checkpoints").mkdir()
    for n in (3000, 6000):
        (tmp_path / "checkpoints" / f"model_{n}_steps.zip").write_bytes(b"")
    (tmp_path / "checkpoints" / "model_vecnormalize_9000_steps.pkl").write_bytes(b"")
    row = trial_row({"trial": "s2", "seed": 2, "overrides": {}}, tmp_path)
    assert row["timesteps"] == 6000


