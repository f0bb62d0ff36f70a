"""Benchmark policies against the hand-tuned controller over slope sets, on identical episodes.

    python evaluate.py --policy baseline --policy constant:models/constant.json \\
        --policy models/ppo --slope-set paper --slope-set downhill --slope-set hard \\
        --episodes 12 --seed 0 --out results/

Policies (``--policy``, repeatable):
  baseline              the hand-tuned gains (zero residual)
  constant:PATH         a fixed residual action from a JSON file (agents/constant.py)
  PATH                  an SB3 PPO run folder (best_model.zip or model.zip, with its
                        VecNormalize statistics beside it) or a model .zip
Loading an SB3 model unpickles it and runs its code: load only files you trust.

Ground (``--slope-set`` and ``--terrain``, repeatable; default: paper): named sets
(flat, paper, uphill, downhill, mixed, steep, test, val, train, hard) or a custom ground
"x_start:angle_deg,..." e.g. "0.3:9.5,1.1:-4". Every policy runs the same seeded episodes.
Each episode draws its own nuisances (the slopes' start and angle jittered by up to 2 cm and
0.5 deg, friction 0.8-1.2; biped_slope_env.benchmark.PERTURBATION), so that
repeated episodes are independent and the confidence intervals hold; --exact walks the grounds
as given (the paper's own case: --slope-set paper --exact).

Per policy and set: success rate (walked the course without falling) with a 95% Wilson interval,
distance, mean absolute slope-estimate error, COG and torso RMS, energy, and the gains used,
as a table on the terminal, results.json, results.csv, episodes.json and plots in --out.
"""

from __future__ import annotations

import argparse
import csv
import functools
import io
import json
import os
import pathlib
import pickle
import sys
import tempfile
import zipfile
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from agents.baseline import BaselinePolicy
from agents.constant import ConstantPolicy
from biped_slope_env.benchmark import (
    EpisodeSpec,
    aggregate,
    paired_success,
    perturbed,
    run_policy_episode,
    suite,
)
from biped_slope_env.fileio import atomic_write_text
from biped_slope_env.terrain import parse_terrain

RESULT_KEYS = ("policy", "slope_set", "episodes", "success_rate", "success_ci95", "distance_m",
               "slope_error_deg", "cog_rms_m", "torso_rms_deg", "energy_j")


class PolicyError(ValueError):
    """A policy file that is missing, corrupted or does not fit the env."""


def _sb3_paths(path: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path | None]:
    if path.is_dir():
        for name, stats in (("best_model.zip", "best_vecnormalize.pkl"),
                            ("model.zip", "vecnormalize.pkl")):
            if (path / name).exists():
                s = path / stats
                if not s.exists():
                    s = path / "vecnormalize.pkl"
                return path / name, s if s.exists() else None
        raise PolicyError(f"{path}: no best_model.zip or model.zip in this folder")
    if not path.exists():
        raise PolicyError(f"{path}: no such file or folder")
    stem = "best_vecnormalize.pkl" if path.name.startswith("best") else "vecnormalize.pkl"
    s = path.with_name(stem)
    return path, s if s.exists() else None


# env settings that belong to the policy (what it observes and how often it acts), taken from
# the config.yml a train.py run wrote beside the model; the task conditions are the suite's
POLICY_ENV_KWARGS = ("controller_obs", "decision_period_s", "gain_ratio")


def _policy_env_kwargs(folder: pathlib.Path) -> dict:
    cfg = folder / "config.yml"
    if not cfg.exists():
        return {}
    import yaml

    try:
        env_kwargs = (yaml.safe_load(cfg.read_text()) or {}).get("config", {}).get(
            "env_kwargs", {}) or {}
    except (yaml.YAMLError, AttributeError) as e:
        raise PolicyError(f"{cfg}: corrupted run config: {e}") from None
    return {k: env_kwargs[k] for k in POLICY_ENV_KWARGS if k in env_kwargs}


class SB3Policy:
    """A saved PPO model with the observation normalization it was trained with."""

    def __init__(self, path: str) -> None:
        from stable_baselines3 import PPO

        model_path, stats_path = _sb3_paths(pathlib.Path(path))
        self.env_kwargs = _policy_env_kwargs(model_path.parent)
        from biped_slope_env.env import CONTROLLER_OBS_SIZE, OBS_SIZE

        n_obs = CONTROLLER_OBS_SIZE if self.env_kwargs.get("controller_obs") else OBS_SIZE
        if not zipfile.is_zipfile(model_path):
            raise PolicyError(f"{model_path}: corrupted or not an SB3 model (not a zip archive)")
        try:
            self.model = PPO.load(str(model_path), device="cpu")
        except Exception as e:  # noqa: BLE001  (any unpickling failure means a bad file)
            raise PolicyError(f"{model_path}: cannot be loaded as an SB3 PPO model: {e}") from None
        shape = self.model.observation_space.shape
        if shape != (n_obs,):
            raise PolicyError(f"{model_path}: the model expects observations of shape {shape}, "
                              f"BipedSlope-v0 gives ({n_obs},): trained on another env or "
                              "version")
        if self.model.action_space.shape != (6,):
            raise PolicyError(f"{model_path}: the model's actions have shape "
                              f"{self.model.action_space.shape}, BipedSlope-v0 takes (6,)")
        self.vecnormalize = None
        if stats_path is not None:
            try:
                with open(stats_path, "rb") as f:
                    self.vecnormalize = pickle.load(f)
                mean = self.vecnormalize.obs_rms.mean
            except Exception as e:  # noqa: BLE001
                raise PolicyError(f"{stats_path}: corrupted VecNormalize statistics: {e}") from None
            if mean.shape != (n_obs,):
                raise PolicyError(f"{stats_path}: statistics for observations of shape "
                                  f"{mean.shape}, BipedSlope-v0 gives ({n_obs},)")
        self.name = f"ppo:{model_path.parent.name}/{model_path.stem}"
        self.offset = None  # a residual policy's fixed action (train.py --action-offset)
        off = model_path.parent / "action_offset.json"
        if off.exists():
            try:
                self.offset = np.asarray(json.loads(off.read_text())["action"], np.float32)
            except (json.JSONDecodeError, KeyError, TypeError) as e:
                raise PolicyError(f"{off}: corrupted action offset: {e}") from None
            if self.offset.shape != (6,):
                raise PolicyError(f"{off}: the offset must hold 6 numbers")

    def normalize_obs(self, obs):
        return obs if self.vecnormalize is None else self.vecnormalize.normalize_obs(obs)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, state = self.model.predict(observation, state, episode_start, deterministic)
        if self.offset is not None:
            action = np.clip(self.offset + action, -1.0, 1.0)
        return action, state


@functools.lru_cache(maxsize=8)
def load_policy(spec: str):
    """A policy from its command-line spec (cached per process)."""
    if spec == "baseline":
        return BaselinePolicy()
    if spec.startswith("constant:"):
        try:
            return ConstantPolicy.load(spec.split(":", 1)[1])
        except (FileNotFoundError, ValueError) as e:
            raise PolicyError(str(e)) from None
    return SB3Policy(spec)


def policy_name(spec: str) -> str:
    return load_policy(spec).name


def _job(args):
    spec_str, episode, record, video = args
    policy = load_policy(spec_str)
    norm = getattr(policy, "normalize_obs", None)
    return run_policy_episode(policy, episode, normalize_obs=norm, record=record, video=video,
                              env_kwargs=getattr(policy, "env_kwargs", None))


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", action="append", default=None,
                    help="baseline, constant:PATH or an SB3 run folder / model .zip (repeatable; "
                         "default: baseline)")
    ap.add_argument("--slope-set", action="append", default=None,
                    help="a named slope set (repeatable; default: paper)")
    ap.add_argument("--terrain", action="append", default=None,
                    help='a custom ground "x_start:angle_deg,..." (repeatable)')
    ap.add_argument("--episodes", type=int, default=None,
                    help="episodes per slope set (default: 12; 1 for paper, flat and custom "
                         "grounds with --exact)")
    ap.add_argument("--exact", action="store_true",
                    help="walk the named terrains exactly, without the per-episode nuisances "
                         "(terrain jitter and friction; benchmark.PERTURBATION) that make "
                         "repeated episodes independent draws")
    ap.add_argument("--seed", type=int, default=0, help="seed of the episodes (default: 0)")
    ap.add_argument("--out", default="results", help="output folder (default: %(default)s)")
    ap.add_argument("--workers", type=int, default=1, help="parallel processes (default: 1)")
    ap.add_argument("--video", action="store_true",
                    help="write an MP4 of the first episode of the first policy")
    ap.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    args = ap.parse_args(argv)
    if args.episodes is not None and args.episodes < 1:
        ap.error("--episodes must be >= 1")
    if args.workers < 1:
        ap.error("--workers must be >= 1")
    return args


def build_sets(args) -> list[tuple[str, list[EpisodeSpec]]]:
    sets = []
    names = args.slope_set or ([] if args.terrain else ["paper"])
    single = args.exact  # exact grounds repeat identically: one episode says it all
    for name in names:
        n = args.episodes or (1 if single and name in ("paper", "flat") else 12)
        sets.append((name, suite(name, n, args.seed, perturb=not args.exact)))
    for text in args.terrain or []:
        terrain = parse_terrain(text)
        n = args.episodes or (1 if single else 12)
        rng = np.random.default_rng(args.seed)
        specs = [EpisodeSpec(terrain, {}, int(s), text) for s in rng.integers(0, 2**31 - 1, n)]
        if not args.exact:
            specs = [perturbed(spec, rng) for spec in specs]
        sets.append((f"terrain:{text}", specs))
    return sets


def main(argv=None) -> int:
    args = parse_args(argv)
    from rich.console import Console
    from rich.table import Table
    from tqdm import tqdm

    console = Console()
    specs = args.policy or ["baseline"]
    try:
        names = [policy_name(s) for s in specs]  # fail fast, before any episode runs
        sets = build_sets(args)
    except (PolicyError, ValueError) as e:
        console.print(f"[red]error:[/red] {e}")
        return 2
    jobs = [(p, set_name, i, ep) for p in specs for set_name, eps in sets
            for i, ep in enumerate(eps)]
    first = (specs[0], sets[0][0], 0)
    work = [(p, ep, not args.no_plots and i == 0, args.video and (p, s, i) == first)
            for p, s, i, ep in jobs]
    if args.workers > 1:
        with ProcessPoolExecutor(args.workers) as ex:
            records = list(tqdm(ex.map(_job, work), total=len(work), desc="episodes"))
    else:
        records = [_job(w) for w in tqdm(work, desc="episodes")]
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, per_episode, recorded = [], [], {}
    for (p, set_name, _, _), rec in zip(jobs, records, strict=True):
        name = names[specs.index(p)]
        if "series" in rec:
            recorded.setdefault(name, rec)
        if "frames" in rec:
            _write_video(out / "episode.mp4", rec.pop("frames"))
            console.print(f"wrote {out / 'episode.mp4'}")
        per_episode.append({"policy": name, "slope_set": set_name,
                            **{k: v for k, v in rec.items() if k not in ("series", "sticks")}})
    for p, name in zip(specs, names, strict=True):
        for set_name, _ in sets:
            recs = [r for (pp, s, _, _), r in zip(jobs, records, strict=True)
                    if pp == p and s == set_name]
            rows.append(aggregate(name, set_name, recs))
    for row in rows:
        row["records"] = [e for e in per_episode
                          if e["policy"] == row["policy"] and e["slope_set"] == row["slope_set"]]
    add_paired(rows)
    atomic_write_text(out / "results.json", json.dumps(rows, indent=2, default=float))
    atomic_write_text(out / "episodes.json", json.dumps(per_episode, indent=2, default=float))
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow(RESULT_KEYS + ("success_ci95_low", "success_ci95_high"))
    for row in rows:
        writer.writerow([row[k] if k != "success_ci95" else "" for k in RESULT_KEYS]
                        + row["success_ci95"])
    atomic_write_text(out / "results.csv", buf.getvalue())
    atomic_write_text(out / "results.md", markdown_table(rows) + "\n" + paired_table(rows))
    table = Table(title=f"{len(per_episode)} episodes, seed {args.seed}")
    for col in ("policy", "set", "n", "success [95% CI]", "distance [m]", "slope err [deg]",
                "COG RMS [cm]", "torso RMS [deg]", "energy [J]"):
        table.add_column(col, justify="right")
    for r in rows:
        lo, hi = r["success_ci95"]
        table.add_row(r["policy"], r["slope_set"], str(r["episodes"]),
                      f"{r['success_rate']:.2f} [{lo:.2f}, {hi:.2f}]", f"{r['distance_m']:.2f}",
                      f"{r['slope_error_deg']:.2f}", f"{100 * r['cog_rms_m']:.2f}",
                      f"{r['torso_rms_deg']:.2f}", f"{r['energy_j']:.0f}")
    console.print(table)
    if not args.no_plots:
        from biped_slope_env import eval_plots

        for path in eval_plots.write_all(rows, recorded, dict(sets), out):
            console.print(f"wrote {path}")
    console.print(f"wrote {out / 'results.json'}, {out / 'results.csv'}, {out / 'episodes.json'}")
    return 0


def add_paired(rows: list[dict]) -> None:
    """``paired``: each row's successes against every other policy's on the same episodes."""
    by_set: dict[str, list[dict]] = {}
    for r in rows:
        by_set.setdefault(r["slope_set"], []).append(r)
    for group in by_set.values():
        for r in group:
            r["paired"] = {o["policy"]: paired_success(r["records"], o["records"])
                           for o in group if o is not r}


def paired_table(rows: list[dict]) -> str:
    """Paired comparisons (exact McNemar) of every policy against the first one given."""
    if len({r["policy"] for r in rows}) < 2:
        return ""
    first = rows[0]["policy"]
    lines = [f"Paired against {first} (same episodes): episodes won / lost, exact McNemar p",
             "", "| slope set | policy | won | lost | p |", "|---|---|---:|---:|---:|"]
    for r in sorted(rows, key=lambda r: r["slope_set"]):
        if r["policy"] == first:
            continue
        c = r["paired"][first]
        lines.append(f"| {r['slope_set']} | {r['policy']} | {c['wins']} | {c['losses']} | "
                     f"{c['p_value']:.3f} |")
    return "\n".join(lines) + "\n"


def markdown_table(rows: list[dict]) -> str:
    """The results as a Markdown table (means with 95% half-widths)."""
    def pm(r, key, scale=1.0, fmt="{:.2f}"):
        half = r.get(f"{key}_ci95")
        v = fmt.format(scale * r[key])
        return v if half is None or not np.isfinite(half) else f"{v} ± {fmt.format(scale * half)}"

    lines = ["| slope set | policy | n | success [95% CI] | distance [m] | slope error [deg] | "
             "COG RMS [cm] | torso RMS [deg] | energy [J] |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in sorted(rows, key=lambda r: r["slope_set"]):
        lo, hi = r["success_ci95"]
        lines.append(f"| {r['slope_set']} | {r['policy']} | {r['episodes']} | "
                     f"{r['success_rate']:.2f} [{lo:.2f}, {hi:.2f}] | {pm(r, 'distance_m')} | "
                     f"{pm(r, 'slope_error_deg')} | {pm(r, 'cog_rms_m', 100)} | "
                     f"{pm(r, 'torso_rms_deg')} | {pm(r, 'energy_j', 1, '{:.0f}')} |")
    return "\n".join(lines) + "\n"


def _write_video(path: pathlib.Path, frames) -> None:
    import imageio.v2 as imageio

    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".mp4")
    os.close(fd)
    imageio.mimsave(tmp, frames, fps=10)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


if __name__ == "__main__":
    sys.exit(main())
