"""Sample efficiency of learners side by side: selection success against decisions, per seed.

    python -m agents.analysis.sample_efficiency --group PPO runs/ppo_context/s0 \\
        runs/ppo_context/s1 runs/ppo_context/s2 --group SAC runs/sac_context/s0 \\
        runs/sac_context/s1 runs/sac_context/s2 --out docs/figures/sample_efficiency.png

Each ``--group LABEL RUN [RUN ...]`` is one learner's seeds (``train.py --out`` folders, run on
the same seeds and the same selection suite). Every run's ``evaluations.npz`` gives its success
on the selection episodes at each evaluation (every ``eval_freq`` decisions); the figure shows
each seed (thin) and the group's mean with the range over its seeds (thick, shaded), on one
pair of axes, decisions on x. Beside the PNG, a JSON of the same numbers (``groups``,
``references``) and, per group, the first evaluation whose seed mean is within 0.02 of the
group's best mean (decisions to reach its plateau). ``--reference LABEL SUCCESS`` draws a
fixed policy's success on the same selection episodes as a dashed line (a residual's base is
where its learner starts).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from biped_slope_env.fileio import atomic_write_text, save_figure  # noqa: E402

PLATEAU = 0.02  # within this of the best mean counts as the plateau


def curve(run: pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    """(decisions, success on the selection episodes) at each evaluation of a run."""
    path = run / "evaluations.npz"
    if not path.exists():
        raise ValueError(f"{run}: no evaluations.npz (a train.py run that selects on a suite)")
    data = np.load(path)
    if "successes" not in data or not data["successes"].size:
        raise ValueError(f"{path}: no successes recorded")
    return np.asarray(data["timesteps"]), data["successes"].mean(axis=1)


def summarise(groups: dict[str, list[pathlib.Path]]) -> dict:
    """Per group: every seed's curve, and the mean and range over seeds on the evaluations all
    of them reached."""
    out = {}
    for label, runs in groups.items():
        curves = {str(r): curve(r) for r in runs}
        n = min(len(t) for t, _ in curves.values())
        t = next(iter(curves.values()))[0][:n]
        for r, (tr, _) in curves.items():
            if not np.array_equal(tr[:n], t):
                raise ValueError(f"{r}: evaluated at other decisions than {runs[0]}")
        s = np.array([v[:n] for _, v in curves.values()])
        mean = s.mean(axis=0)
        plateau = int(t[int(np.argmax(mean >= mean.max() - PLATEAU))])
        out[label] = dict(decisions=t.tolist(), mean=mean.tolist(), low=s.min(axis=0).tolist(),
                          high=s.max(axis=0).tolist(),
                          seeds={r: v.tolist() for r, (_, v) in curves.items()},
                          best_mean=float(mean.max()), decisions_to_plateau=plateau)
    return out


def plot(summary: dict, out: pathlib.Path, references: dict[str, float] | None = None) -> None:
    fig, ax = plt.subplots(figsize=(7, 4))
    for i, (label, value) in enumerate((references or {}).items()):
        ax.axhline(value, color="0.3", ls=("--", ":", "-.")[i % 3], lw=1.2,
                   label=f"{label} ({value:.2f})")
    for i, (label, g) in enumerate(summary.items()):
        t = np.asarray(g["decisions"])
        for v in g["seeds"].values():
            ax.plot(t, np.asarray(v)[:len(t)], color=f"C{i}", alpha=0.35, lw=0.8)
        ax.fill_between(t, g["low"], g["high"], color=f"C{i}", alpha=0.15)
        ax.plot(t, g["mean"], "o-", color=f"C{i}", lw=2,
                label=f"{label} ({len(g['seeds'])} seeds; best mean {g['best_mean']:.2f})")
    ax.set_xlabel("decisions (gait steps) of training")
    ax.set_ylabel("success on the selection episodes of val")
    lowest = min([min(g["low"]) for g in summary.values()] + list((references or {}).values()))
    ax.set_ylim(max(0.0, np.floor(10 * lowest - 1) / 10) - 0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title("Sample efficiency: each seed thin, the mean and range over seeds thick")
    fig.tight_layout()
    save_figure(fig, out, dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--group", nargs="+", action="append", required=True,
                    metavar=("LABEL", "RUN"), help="a learner's label and its seeds' runs")
    ap.add_argument("--reference", nargs=2, action="append", default=[],
                    metavar=("LABEL", "SUCCESS"),
                    help="a fixed policy's success on the same selection episodes (a line)")
    ap.add_argument("--out", required=True, help="the PNG to write (and .json beside it)")
    args = ap.parse_args(argv)
    references = {}
    for label, value in args.reference:
        try:
            references[label] = float(value)
        except ValueError:
            ap.error(f"--reference {label} {value}: the success is a number in [0, 1]")
        if not 0.0 <= references[label] <= 1.0:
            ap.error(f"--reference {label} {value}: the success is a number in [0, 1]")
    groups = {}
    for g in args.group:
        if len(g) < 2:
            ap.error(f"--group {' '.join(g)}: a label and at least one run")
        groups[g[0]] = [pathlib.Path(r) for r in g[1:]]
    try:
        summary = summarise(groups)
    except ValueError as e:
        raise SystemExit(f"error: {e}") from None
    out = pathlib.Path(args.out)
    plot(summary, out, references)
    atomic_write_text(out.with_suffix(".json"),
                      json.dumps(dict(groups=summary, references=references), indent=1))
    for label, g in summary.items():
        where = (f"plateau from {g['decisions_to_plateau']} decisions"
                 if g["decisions_to_plateau"] < g["decisions"][-1]
                 else "best at the last evaluation (no plateau yet)")
        print(f"{label}: best mean {g['best_mean']:.3f}, {where} ({len(g['seeds'])} seeds)")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
