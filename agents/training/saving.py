"""Saving a run so that a crash never leaves half a file, and finding what ``--resume`` continues.

- ``atomic_save_model``, ``atomic_save_vecnormalize``: SB3's saves through a temporary file and
  a rename (``fileio.atomic_path``);
- ``latest_save``: the newest of a run folder's ``model.zip`` and its checkpoints, by step count;
- ``restore_evaluations``: a resumed run's evaluation history and best score, so that a worse
  model cannot replace ``best_model.zip``.
"""

from __future__ import annotations

import json
import pathlib
import re

import numpy as np

from biped_slope_env.fileio import atomic_path

__all__ = ["atomic_save_model", "atomic_save_vecnormalize", "atomic_save_replay_buffer",
           "replay_buffer_path", "latest_save", "restore_evaluations"]


def atomic_save_model(model, path: str | pathlib.Path) -> None:
    """``model.save`` through a temporary file and a rename: a crash never leaves half a zip."""
    with atomic_path(path, suffix=".zip") as tmp:
        model.save(str(tmp))


def atomic_save_vecnormalize(vecnormalize, path: str | pathlib.Path) -> None:
    with atomic_path(path) as tmp:
        vecnormalize.save(str(tmp))


def replay_buffer_path(model_path: str | pathlib.Path) -> pathlib.Path:
    """Where an off-policy learner's replay buffer is saved beside a model."""
    model_path = pathlib.Path(model_path)
    return model_path.with_name(model_path.stem + "_replay_buffer.pkl")


def atomic_save_replay_buffer(model, model_path: str | pathlib.Path) -> None:
    with atomic_path(replay_buffer_path(model_path), suffix=".pkl") as tmp:
        model.save_replay_buffer(str(tmp))


def latest_save(out: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path] | None:
    """(model, vecnormalize) of the latest save in a run folder, by step count."""
    cands = []
    if (out / "model.zip").exists():
        steps = json.loads((out / "summary.json").read_text())["timesteps"] if (
            out / "summary.json").exists() else -1
        cands.append((steps, out / "model.zip", out / "vecnormalize.pkl"))
    for ck in (out / "checkpoints").glob("*_steps.zip"):
        m = re.fullmatch(r"(model|ppo)_(\d+)_steps\.zip", ck.name)
        if m:
            vn = ck.with_name(f"{m.group(1)}_vecnormalize_{m.group(2)}_steps.pkl")
            cands.append((int(m.group(2)), ck, vn))
    if not cands:
        return None
    _, model, vn = max(cands, key=lambda c: c[0])
    return model, vn


def restore_evaluations(eval_cb, path: pathlib.Path) -> None:
    """Give a resumed run's EvalCallback the evaluations and best score of the run so far.

    SB3 keeps them in memory only: without this, a resumed run would overwrite
    ``evaluations.npz`` with its own evaluations and take its first one as a new best, replacing
    a better ``best_model.zip``.
    """
    if not path.exists():
        return
    with np.load(path) as d:
        eval_cb.evaluations_timesteps = [int(t) for t in d["timesteps"]]
        eval_cb.evaluations_results = [list(r) for r in d["results"]]
        eval_cb.evaluations_length = [list(n) for n in d["ep_lengths"]]
        if "successes" in d:
            eval_cb.evaluations_successes = [list(r) for r in d["successes"]]
    if eval_cb.evaluations_results:
        eval_cb.best_mean_reward = float(max(np.mean(r) for r in eval_cb.evaluations_results))
        if hasattr(eval_cb, "best_key"):
            eval_cb.best_key = max(eval_cb.selection_keys())
