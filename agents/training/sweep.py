"""Seeds and hyperparameter grids of training runs, as Ray Tune trials (``sweep.py``).

Every trial is one training run (``run.train``, what ``train.py`` runs) with its own run folder
``<out>/<trial>/`` and config ``<out>/<trial>.yml`` (the base config inherited, the trial's
hyperparameters set), so a trial is what a person would run by hand. ``sweep`` plans the
trials, checks their configs before Ray starts, runs them (a trial with a save resumes it), and
gathers ``sweep.json`` and ``sweep.csv``: one row per trial with its best selection.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import pathlib
import re
import sys
from dataclasses import dataclass

import numpy as np
import yaml

from agents.training.config import ENV_ID
from biped_slope_env.fileio import atomic_write_text

__all__ = ["SweepArgs", "sweep", "parse_seeds", "parse_grid", "trials", "trial_config",
           "trial_train_args", "run_trial", "trial_row", "gather"]


@dataclass
class SweepArgs:
    """What a sweep is asked to do; the training fields left None take the config's value."""

    out: str
    """The sweep's folder."""
    config: str = "agents/configs/ppo.yml"
    """The base config every trial inherits."""
    seeds: str = "0-4"
    """Seeds, e.g. ``0-4`` or ``0,2``."""
    grid: list[str] | None = None
    """Hyperparameters' values, ``NAME=V1,V2`` each; the grid is their product."""
    timesteps: int | None = None
    """Env steps per trial."""
    eval_freq: int | None = None
    """Every trial's evaluation period [env steps]."""
    eval_episodes: int | None = None
    """Every trial's selection episodes per suite."""
    eval_sets: list[str] | None = None
    """Every trial's selection suites."""
    checkpoint_freq: int | None = None
    """Every trial's checkpoint period (what an interrupted trial resumes from)."""
    n_envs: int = 1
    """Envs per trial."""
    action_offset: str | None = None
    """Every trial a residual around these gains."""
    cpus_per_trial: float = 1.0
    """CPUs Ray reserves per trial."""
    address: str | None = None
    """A Ray cluster's address (None: a Ray of its own on this machine)."""
    resume: bool = False
    """Continue the sweep in ``out``."""


def trial_train_args(args: SweepArgs) -> dict:
    """The training arguments every trial shares (``run.TrainArgs`` fields), paths absolute."""
    offset = str(pathlib.Path(args.action_offset).resolve()) if args.action_offset else None
    given = {"timesteps": args.timesteps, "eval_freq": args.eval_freq,
             "eval_episodes": args.eval_episodes, "action_offset": offset,
             "checkpoint_freq": args.checkpoint_freq, "eval_sets": args.eval_sets or None}
    return {k: v for k, v in given.items() if v is not None}


def parse_seeds(text: str) -> list[int]:
    """``"0-4"`` or ``"0,2,5"`` as a list of seeds."""
    out = []
    for part in text.split(","):
        lo, sep, hi = part.partition("-")
        try:
            out += list(range(int(lo), int(hi) + 1)) if sep else [int(lo)]
        except ValueError:
            raise ValueError(f"--seeds {text!r}: expected e.g. 0-4 or 0,2,5") from None
    if not out or len(set(out)) != len(out):
        raise ValueError(f"--seeds {text!r}: give distinct seeds")
    return out


def parse_grid(items: list[str]) -> dict[str, list]:
    """``["learning_rate=1e-4,3e-4"]`` as {name: [values]} (YAML-parsed values)."""
    grid = {}
    for item in items:
        name, sep, values = item.partition("=")
        if not sep or not values:
            raise ValueError(f"--grid {item!r}: expected NAME=V1,V2,...")
        grid[name.strip()] = [yaml.safe_load(v) for v in values.split(",")]
    return grid


def trials(seeds: list[int], grid: dict[str, list]) -> list[dict]:
    """Every (grid point, seed): {"trial": name, "seed": s, "overrides": {...}}."""
    names = list(grid)
    out = []
    for values in itertools.product(*(grid[n] for n in names)) if names else [()]:
        overrides = dict(zip(names, values, strict=True))
        tag = "_".join(f"{n}={v}" for n, v in overrides.items())
        for s in seeds:
            out.append({"trial": f"{tag + '_' if tag else ''}s{s}", "seed": s,
                        "overrides": overrides})
    return out


def trial_config(base: pathlib.Path, overrides: dict, path: pathlib.Path) -> pathlib.Path:
    """A trial's config: the base config with ``overrides`` (it inherits the base, ``base:``),
    checked as a training run checks it."""
    from agents.training.config import load_config

    atomic_write_text(path, yaml.safe_dump({"base": str(base), ENV_ID: dict(overrides)},
                                           sort_keys=False))
    load_config(path)  # the same checks train.py makes: a bad name fails here, in one line
    return path


def run_trial(config: dict) -> None:
    """The Ray Tune trainable: one training run (``run.train``, what ``train.py`` runs), then
    its best selection reported; a trial with a save resumes it."""
    from ray import tune

    from agents.training.run import TrainArgs, train

    out = pathlib.Path(config["out"])
    run = out / config["trial"]
    cfg = trial_config(pathlib.Path(config["base_config"]), config["overrides"],
                       out / f"{config['trial']}.yml")
    resume = run.exists() and (run / "model.zip").exists()
    args = TrainArgs(out=str(run), config=str(cfg), seed=config["seed"],
                     n_envs=config["n_envs"], resume=resume, progress=False,
                     command=f"sweep.py trial {config['trial']} of {out}",
                     **config["train_args"])
    rc = train(args)
    if rc not in (0,):
        raise RuntimeError(f"the training run exited with {rc} for trial {config['trial']}")
    tune.report(trial_row(config, run))


def trial_row(trial: dict, run: pathlib.Path) -> dict:
    """A trial's results row, read from its run folder."""
    row = {"trial": trial["trial"], "seed": trial["seed"], **{f"hp/{k}": v for k, v in
                                                             trial["overrides"].items()},
           "run_dir": str(run), "timesteps": 0, "val_success": float("nan"),
           "val_return": float("nan"), "best_at": 0, "evaluations": 0}
    if (run / "summary.json").exists():
        row["timesteps"] = json.loads((run / "summary.json").read_text())["timesteps"]
    else:  # stopped before its summary: the steps its latest checkpoint holds
        done = [int(m.group(2)) for ck in (run / "checkpoints").glob("*_steps.zip")
                if (m := re.fullmatch(r"(model|ppo)_(\d+)_steps\.zip", ck.name))]
        row["timesteps"] = max(done, default=0)
    if (run / "evaluations.npz").exists():
        with np.load(run / "evaluations.npz") as d:
            ret = d["results"].mean(axis=1)
            succ = d["successes"].mean(axis=1) if "successes" in d else np.zeros(len(ret))
            best = max(range(len(ret)), key=lambda i: (succ[i], ret[i]))
            row.update(val_success=float(succ[best]), val_return=float(ret[best]),
                       best_at=int(d["timesteps"][best]), evaluations=len(ret))
    return row


def gather(out: pathlib.Path, planned: list[dict]) -> list[dict]:
    """Write ``sweep.json`` and ``sweep.csv`` from the trial folders; return the rows."""
    rows = [trial_row(t, out / t["trial"]) for t in planned]
    atomic_write_text(out / "sweep.json", json.dumps(rows, indent=2))
    buf = io.StringIO()
    keys = list(dict.fromkeys(k for r in rows for k in r))
    writer = csv.DictWriter(buf, fieldnames=keys)
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(out / "sweep.csv", buf.getvalue())
    return rows


def sweep(args: SweepArgs) -> int:
    """Plan the trials, check every config, run them on Ray Tune (resuming with ``resume``),
    gather the table: 0, 1 if a trial failed, 2 with a one-line error before Ray starts."""
    out = pathlib.Path(args.out).resolve()
    try:
        seeds, grid = parse_seeds(args.seeds), parse_grid(args.grid or [])
        base = pathlib.Path(args.config).resolve()
        if not base.exists():
            raise FileNotFoundError(f"{base}: no such config")
        planned = trials(seeds, grid)
        out.mkdir(parents=True, exist_ok=True)
        for t in planned:  # every trial's config is checked before Ray starts
            trial_config(base, t["overrides"], out / f"{t['trial']}.yml")
        if (out / "ray").exists() and not args.resume:
            raise ValueError(f"{out} already holds a sweep: pass --resume, or another --out")
    except (ValueError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    import ray
    from ray import tune

    train_args = trial_train_args(args)
    common = {"out": str(out), "base_config": str(base),
              "n_envs": args.n_envs, "train_args": train_args}
    space = {"trial_spec": tune.grid_search([{**common, **t} for t in planned])}
    trainable = tune.with_resources(lambda c: run_trial(c["trial_spec"]),
                                    {"cpu": args.cpus_per_trial})
    # without --address a Ray of its own on this machine, never one found running here
    ray.init(address=args.address or "local", include_dashboard=False, log_to_driver=False,
             ignore_reinit_error=True)
    exp = out / "ray" / "sweep"
    if args.resume and tune.Tuner.can_restore(str(exp)):
        tuner = tune.Tuner.restore(str(exp), trainable, resume_errored=True)
    else:
        tuner = tune.Tuner(trainable, param_space=space,
                           run_config=tune.RunConfig(name="sweep", storage_path=str(out / "ray"),
                                                     verbose=1))
    results = tuner.fit()
    rows = gather(out, planned)
    errors = [r for r in results if r.error]
    print(f"{len(rows)} trials, {len(errors)} failed; wrote {out / 'sweep.json'}, "
          f"{out / 'sweep.csv'}")
    for r in rows:
        print(f"  {r['trial']}: {r['timesteps']} steps, val success {r['val_success']:.3f} "
              f"(return {r['val_return']:.1f}) at {r['best_at']}")
    return 1 if errors else 0
