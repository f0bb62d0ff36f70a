"""sweep.py: a tiny two-trial sweep on Ray Tune, locally, gathered into one table."""

import json
import pathlib

import pytest
import yaml

pytest.importorskip("ray")

import evaluate  # noqa: E402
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


def test_a_two_trial_sweep_runs_gathers_and_evaluates(tmp_path):
    raw = yaml.safe_load((ROOT / "agents" / "configs" / "ppo.yml").read_text())
    raw["BipedSlope-v0"].update(n_envs=1, n_steps=64, batch_size=32, n_epochs=1)
    raw["BipedSlope-v0"]["env_kwargs"] = {"slope_set": "train"}
    cfg = tmp_path / "tiny.yml"
    cfg.write_text(yaml.safe_dump(raw))
    out = tmp_path / "sweep"
    rc = sweep.main(["--config", str(cfg), "--seeds", "0-1", "--out", str(out), "--timesteps",
                     "64", "--eval-freq", "64", "--eval-episodes", "1", "--cpus-per-trial", "1"])
    assert rc == 0
    rows = json.loads((out / "sweep.json").read_text())
    assert [r["trial"] for r in rows] == ["s0", "s1"]
    for r in rows:
        assert r["timesteps"] >= 64 and r["evaluations"] >= 1 and 0.0 <= r["val_success"] <= 1.0
        assert (pathlib.Path(r["run_dir"]) / "best_model.zip").exists()
    assert (out / "sweep.csv").read_text().startswith("trial,seed")
    res = tmp_path / "res"
    assert evaluate.main(["--policy", f"sweep:{out}", "--slope-set", "paper", "--episodes", "1",
                          "--steps", "1", "--no-plots", "--out", str(res)]) == 0
    names = sorted({r["policy"] for r in json.loads((res / "episodes.json").read_text())})
    assert len(names) == 2 and "s0" in names[0] and "s1" in names[1]
