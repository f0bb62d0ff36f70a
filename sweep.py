"""Seeds and hyperparameter grids of train.py, run as Ray Tune trials.

    python sweep.py --config agents/configs/ppo_residual.yml --seeds 0-4 --out runs/sweep
    python sweep.py --config agents/configs/ppo.yml --seeds 0-1 --grid learning_rate=1e-4,3e-4 \\
        --grid gamma=0.95,0.99 --out runs/sweep_grid
    python sweep.py ... --address ray://head:10001      # the same sweep on a Ray cluster
    python sweep.py ... --resume                       # continue an interrupted sweep

Every trial is ``train.py`` itself (``train.main``) with its own run folder
``<out>/<trial>/`` and its own config file ``<out>/<trial>.yml`` (inheriting the base config,
with the trial's hyperparameters), so a trial is exactly what a person would run by hand, and
``evaluate.py`` and ``agents.training.learning_curve`` read its folder like any other run. Locally,
Ray runs as many trials side by side as there are CPUs (``--cpus-per-trial`` each, one env per
trial by default); with ``--address`` the same command uses a cluster (the project must be
installed on its nodes).

Resuming: an interrupted sweep restarts with ``--resume``. Ray Tune restores its experiment
(``<out>/ray/``), and each trial's ``train.py`` continues its own run folder from the latest
save (``train.py --resume``), with the step count intact; finished trials are not rerun.

The results gather into ``<out>/sweep.json`` and ``sweep.csv``: one row per trial with its
seed, its hyperparameters, the steps it trained and its best ``val`` evaluation (success rate
first, return second; the one its ``best_model.zip`` holds). ``evaluate.py --policy
sweep:<out>`` evaluates every trial's best model; ``python -m agents.training.learning_curve
--sweep <out>`` plots every trial's curves on one figure.
"""

from __future__ import annotations

import argparse
import csv
import io
import itertools
import json
import pathlib
import re
import sys

import numpy as np
import yaml

from biped_slope_env.fileio import atomic_write_text

ROOT = pathlib.Path(__file__).resolve().parent
ENV_ID = "BipedSlope-v0"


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
    checked as train.py checks it."""
    from agents.training.config import load_config

    atomic_write_text(path, yaml.safe_dump({"base": str(base), ENV_ID: dict(overrides)},
                                           sort_keys=False))
    load_config(path)  # the same checks train.py makes: a bad name fails here, in one line
    return path


def run_trial(config: dict) -> None:
    """The Ray Tune trainable: one train.py run, then its best val evaluation reported."""
    sys.path.insert(0, config["root"])  # train.py and agents/ live beside this file
    from ray import tune

    import train

    out = pathlib.Path(config["out"])
    run = out / config["trial"]
    cfg = trial_config(pathlib.Path(config["base_config"]), config["overrides"],
                       out / f"{config['trial']}.yml")
    argv = ["--config", str(cfg), "--seed", str(config["seed"]), "--out", str(run),
            "--n-envs", str(config["n_envs"]), "--no-progress", *config["train_args"]]
    if run.exists() and (run / "model.zip").exists():
        argv.append("--resume")
    rc = train.main(argv)
    if rc not in (0,):
        raise RuntimeError(f"train.py exited with {rc} for trial {config['trial']}")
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


def sweep_runs(path: str | pathlib.Path) -> list[pathlib.Path]:
    """The run folders of a gathered sweep (``evaluate.py --policy sweep:<out>``)."""
    table = pathlib.Path(path) / "sweep.json"
    if not table.exists():
        raise FileNotFoundError(f"{table}: no gathered sweep there (run sweep.py first)")
    return [pathlib.Path(r["run_dir"]) for r in json.loads(table.read_text())]


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default="agents/configs/ppo.yml",
                    help="the base config every trial inherits (default: %(default)s)")
    ap.add_argument("--seeds", default="0-4", help="seeds, e.g. 0-4 or 0,2 (default: %(default)s)")
    ap.add_argument("--grid", action="append", default=[], metavar="NAME=V1,V2",
                    help="a hyperparameter's values (repeatable; the grid is their product)")
    ap.add_argument("--out", required=True, help="the sweep's folder")
    ap.add_argument("--timesteps", type=int, default=None, help="per trial (train.py's)")
    ap.add_argument("--eval-freq", type=int, default=None, help="train.py's --eval-freq")
    ap.add_argument("--eval-episodes", type=int, default=None,
                    help="train.py's --eval-episodes")
    ap.add_argument("--eval-set", action="append", default=[], metavar="SET",
                    help="train.py's --eval-set (repeatable: --eval-set val --eval-set "
                         "val_changing selects on both)")
    ap.add_argument("--checkpoint-freq", type=int, default=None,
                    help="train.py's --checkpoint-freq (what an interrupted trial resumes from)")
    ap.add_argument("--n-envs", type=int, default=1, help="envs per trial (default: 1)")
    ap.add_argument("--action-offset", default=None, metavar="GAINS_JSON",
                    help="train.py's --action-offset: every trial a residual around it")
    ap.add_argument("--cpus-per-trial", type=float, default=1.0,
                    help="CPUs Ray reserves for each trial: as many trials run side by side as "
                         "the machine (or cluster) has CPUs over this; raise it with n_envs > 1 "
                         "(default: %(default)s)")
    ap.add_argument("--address", default=None,
                    help="a Ray cluster's address (default: start Ray on this machine)")
    ap.add_argument("--resume", action="store_true", help="continue the sweep in --out")
    args = ap.parse_args(argv)
    return args


def trial_train_args(args) -> list[str]:
    """The train.py flags every trial shares, from the sweep's own (paths made absolute)."""
    out = []
    offset = str(pathlib.Path(args.action_offset).resolve()) if args.action_offset else None
    for flag, v in (("--timesteps", args.timesteps), ("--eval-freq", args.eval_freq),
                    ("--eval-episodes", args.eval_episodes), ("--action-offset", offset),
                    ("--checkpoint-freq", args.checkpoint_freq)):
        if v is not None:
            out += [flag, str(v)]
    for name in args.eval_set:
        out += ["--eval-set", name]
    return out


def main(argv=None) -> int:
    args = parse_args(argv)
    out = pathlib.Path(args.out).resolve()
    try:
        seeds, grid = parse_seeds(args.seeds), parse_grid(args.grid)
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
    common = {"root": str(ROOT), "out": str(out), "base_config": str(base),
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


if __name__ == "__main__":
    sys.exit(main())
