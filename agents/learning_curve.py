"""Learning curves of a train.py run: training return (TensorBoard) and held-out evaluations.

    python -m agents.learning_curve runs/ppo_s0 --out docs/learning_curve.png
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
    ap.add_argument("run", help="a train.py --out folder")
    ap.add_argument("--out", default=None, help="PNG to write (default: RUN/learning_curve.png)")
    args = ap.parse_args(argv)
    run = pathlib.Path(args.run)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    s, v = read_scalars(run, "rollout/ep_rew_mean")
    axes[0].plot(s, v, label="training episodes (mean of last 100)")
    ev = run / "evaluations.npz"
    if ev.exists():
        data = np.load(ev)
        r = data["results"]
        axes[0].errorbar(data["timesteps"], r.mean(axis=1), yerr=r.std(axis=1), fmt="o-",
                         capsize=3, label="held-out val set (deterministic)")
    axes[0].set_xlabel("env steps")
    axes[0].set_ylabel("episode return")
    axes[0].legend(fontsize=8)
    axes[0].grid(alpha=0.3)
    s, v = read_scalars(run, "rollout/ep_len_mean")
    axes[1].plot(s, v, color="C2")
    axes[1].set_xlabel("env steps")
    axes[1].set_ylabel("episode length [decisions]")
    axes[1].grid(alpha=0.3)
    fig.suptitle(f"PPO learning curves: {run}")
    fig.tight_layout()
    out = pathlib.Path(args.out or run / "learning_curve.png")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
