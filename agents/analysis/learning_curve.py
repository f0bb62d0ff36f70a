"""Learning curves of a train.py run: training return (TensorBoard) and held-out evaluations.

    python -m agents.analysis.learning_curve runs/ppo_s0 --out docs/learning_curve.png
    python -m agents.analysis.learning_curve runs/ppo_wide_s0 runs/ppo_wide_s1 \
        --out docs/learning_curve_wide.png
    python -m agents.analysis.learning_curve --sweep runs/sweep --out figures/curves.png

Panels: the training return (TensorBoard) with each evaluation's mean return, the episode
length, and each evaluation's success rate on ``val`` (runs that select on a fixed suite).
"""

from __future__ import annotations

import argparse
import glob
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from biped_slope_env.fileio import save_figure


def read_scalars(run: pathlib.Path, tag: str) -> tuple[np.ndarray, np.ndarray]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    steps, values = [], []
    for d in sorted(glob.glob(str(run / "tb" / "*"))):
        ea = EventAccumulator(d)
        ea.Reload()
        if tag in ea.Tags()["scalars"]:
            for e in ea.Scalars(tag):
                steps.append(e.step)
                values.append(e.value)
    order = np.argsort(steps, kind="stable")
    return np.asarray(steps)[order], np.asarray(values)[order]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", nargs="*",
                    help="train.py --out folder(s); several (e.g. seeds) share the axes")
    ap.add_argument("--sweep", action="append", default=[],
                    help="a folder gathered by sweep.py: all its trials (repeatable)")
    ap.add_argument("--out", default=None,
                    help="PNG to write (default: RUN/learning_curve.png of the first run)")
    args = ap.parse_args(argv)
    from agents.policies import expand_specs

    runs = [pathlib.Path(r) for r in expand_specs([*args.run,
                                                     *(f"sweep:{d}" for d in args.sweep)])]
    if not runs:
        ap.error("give run folders or --sweep")
    # a run's label: its folder's name, or parent/name where two sweeps share trial names
    short = [r.name for r in runs]
    labels = [f"{r.parent.name}/{r.name}" if short.count(r.name) > 1 else r.name for r in runs]
    fig, axes = plt.subplots(1, 3, figsize=(15, 3.6))
    for i, (run, label) in enumerate(zip(runs, labels, strict=True)):
        name = f"{label}: " if len(runs) > 1 else ""
        s, v = read_scalars(run, "rollout/ep_rew_mean")
        axes[0].plot(s, v, color=f"C{i}", label=f"{name}training episodes (mean of last 100)")
        ev = run / "evaluations.npz"
        if ev.exists():
            data = np.load(ev)
            r = data["results"]
            axes[0].errorbar(data["timesteps"], r.mean(axis=1), yerr=r.std(axis=1), fmt="o--",
                             color=f"C{i}", capsize=3,
                             label=f"{name}val (the selection subset, deterministic)")
            if "successes" in data and data["successes"].size:
                axes[2].plot(data["timesteps"], data["successes"].mean(axis=1), "o-",
                             color=f"C{i}", label=label)
        s, v = read_scalars(run, "rollout/ep_len_mean")
        axes[1].plot(s, v, color=f"C{i}", label=label)
    axes[0].set_xlabel("env steps")
    axes[0].set_ylabel("episode return")
    axes[0].legend(fontsize=8)
    axes[0].grid(alpha=0.3)
    axes[1].set_xlabel("env steps")
    axes[1].set_ylabel("episode length [decisions]")
    axes[1].grid(alpha=0.3)
    axes[2].set_xlabel("env steps")
    axes[2].set_ylabel("val success rate")
    axes[2].set_ylim(-0.02, 1.02)
    axes[2].grid(alpha=0.3)
    if len(runs) > 1:
        axes[1].legend(fontsize=8)
    fig.suptitle("PPO learning curves: " + ", ".join(labels))
    fig.tight_layout()
    out = pathlib.Path(args.out or runs[0] / "learning_curve.png")
    save_figure(fig, out, dpi=110)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
