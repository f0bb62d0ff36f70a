"""The baseline controller over single slopes (the README's table), and over where they begin.

    python benchmarks/slope_range.py [--steps 10] [--workers 2]          # the README's table
    python benchmarks/slope_range.py --sweep --out results/sweep/        # start x angle, ridges

Table: for each slope (starting at 0.22 m, unknown to the controller): steps walked, fall, and
the slope estimate's error at every landing where both feet stand on the slope.

``--sweep``: every single slope starting from 0.17 to 0.60 m every 1 cm, at angles from -20 to
+30 deg (every 1 deg from -15 to +5, every 2-3 deg beyond), and two-segment ridges and valleys
(up then down, down then up, down then steeper down; both angles within ±12 deg, the second
segment 0.3-0.6 m after the first, walked over a 14-step course so that both are walked). For
each ground: steps walked or the fall, the worst estimate error over landings with both feet on
one slope, and the support foot's largest roll relative to the ground under it
(``EpisodeLog.max_support_roll_deg``). Writes ``sweep.json``, ``sweep.csv``, ``summary.md``
and ``heatmap.png`` (angle x start, coloured by steps walked) into ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import pathlib
import time

import numpy as np

from agents.harness.workers import process_pool
from biped_slope_env.fileio import atomic_write_text, save_figure
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.simulation import run_episode
from biped_slope_env.terrain import Terrain

ANGLES = (0.0, 3.0, 5.0, 7.18, 10.0, 15.0, 20.0, -3.0, -5.0, -7.18, -10.0)

SWEEP_STARTS_M = tuple(round(0.17 + 0.01 * i, 2) for i in range(44))  # 0.17 .. 0.60
SWEEP_ANGLES_DEG = (-20.0, -17.5, *(float(a) for a in range(-15, 0)),
                    *(float(a) for a in range(1, 6)), 7.0, 9.0, 11.0, 13.0, 15.0, 17.5, 20.0,
                    22.5, 25.0, 27.5, 30.0)
RIDGE_PAIRS_DEG = (  # (first, second): up-down (ridges), down-up (valleys), down-steeper
    (4, -4), (8, -8), (12, -12), (6, -10), (10, -6),
    (-4, 4), (-8, 8), (-12, 12), (-6, 10), (-10, 6),
    (-3, -8), (-5, -10), (-6, -12), (-2, -12))
RIDGE_FIRST_M = (0.20, 0.25, 0.30)
RIDGE_GAP_M = (0.3, 0.45, 0.6)
COURSE_STEPS = 10
RIDGE_COURSE_STEPS = 14


def walk(segments: tuple, steps: int) -> dict:
    """One ground walked by the baseline controller, scored."""
    sim, log = run_episode(DEFAULT_PARAMS, Terrain(list(segments)), steps=steps)
    on = [t.error_deg for t in log.truth if t.both_on_slope or not segments]  # flat: every one
    slip = max((t.support_slip_m for t in log.truth), default=float("nan"))
    return dict(segments=[list(s) for s in segments], course=steps, steps=log.steps,
                fallen=log.fallen, reason=log.fall_reason, n_est=len(on),
                max_err=max(map(abs, on)) if on else float("nan"),
                mean_err=float(np.mean(on)) if on else float("nan"), slip_mm=1000 * slip,
                sat=log.saturated_ticks / max(1, log.ticks),
                roll_deg=log.max_support_roll_deg,
                success=bool(log.steps >= steps and not log.fallen))


def passes(row: dict) -> bool:
    """A ground passes: it walked its course and no on-slope estimate is off by more than 1°."""
    return bool(row["success"] and not (row["max_err"] > 1.0))


def _walk_job(args) -> dict:
    return walk(*args)


def table(steps: int, workers: int) -> None:
    jobs = [(((0.22, a),) if a else (), steps) for a in ANGLES]
    with process_pool(workers) as ex:
        rows = list(ex.map(_walk_job, jobs))
    print("| slope [deg] | steps | fall | estimates on slope | max abs error [deg] | "
          "mean error [deg] | max support slip [mm/step] | saturated ticks |")
    print("|---:|---:|:---:|---:|---:|---:|---:|---:|")
    for a, r in zip(ANGLES, rows, strict=True):
        print(f"| {a:+.2f} | {r['steps']} | {r['reason'] if r['fallen'] else 'no'} | "
              f"{r['n_est']} | {r['max_err']:.2f} | {r['mean_err']:+.2f} | {r['slip_mm']:.1f} | "
              f"{100 * r['sat']:.2f}% |")


def sweep_jobs() -> list[tuple[tuple, int, str]]:
    singles = [(((x, a),), COURSE_STEPS, "single") for a in SWEEP_ANGLES_DEG
               for x in SWEEP_STARTS_M]
    ridges = [(((x, a1), (round(x + gap, 2), a2)), RIDGE_COURSE_STEPS,
               "ridge" if a1 > 0 > a2 else "valley" if a1 < 0 < a2 else "steeper")
              for a1, a2 in RIDGE_PAIRS_DEG for x in RIDGE_FIRST_M for gap in RIDGE_GAP_M]
    return singles + ridges


def sweep(out: pathlib.Path, workers: int) -> None:
    from tqdm import tqdm

    jobs = sweep_jobs()
    t0 = time.time()
    with process_pool(workers) as ex:
        rows = list(tqdm(ex.map(_walk_job, [(segs, steps) for segs, steps, _ in jobs],
                                chunksize=4), total=len(jobs), desc="grounds"))
    for row, (_, _, kind) in zip(rows, jobs, strict=True):
        row["kind"] = kind
    wall = time.time() - t0
    atomic_write_text(out / "sweep.json", json.dumps(
        {"wall_s": wall, "workers": workers, "rows": rows}, indent=1, default=float))
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["kind", "segments", "course", "steps", "success", "fall_reason",
                "max_abs_err_deg", "max_support_roll_deg"])
    for r in rows:
        w.writerow([r["kind"], " ".join(f"{x:g}:{a:g}" for x, a in r["segments"]), r["course"],
                    r["steps"], r["success"], r["reason"], r["max_err"], r["roll_deg"]])
    atomic_write_text(out / "sweep.csv", buf.getvalue())
    atomic_write_text(out / "summary.md", summary(rows, wall, workers))
    heatmap(rows, out / "heatmap.png")
    print(summary(rows, wall, workers))
    print(f"wrote {out / 'sweep.json'}, {out / 'sweep.csv'}, {out / 'summary.md'}, "
          f"{out / 'heatmap.png'}")


def _band(rows: list[dict], test) -> str:
    sel = [r for r in rows if test(r)]
    ok = [r for r in sel if passes(r)]
    return f"{len(ok)}/{len(sel)}" if sel else "-"


def summary(rows: list[dict], wall_s: float, workers: int) -> str:
    """The issue's criteria, counted: walked 10 steps, no fall, on-slope estimates within 1 deg."""
    singles = [r for r in rows if r["kind"] == "single"]

    def angle(r):
        return r["segments"][0][1]

    lines = [f"{len(rows)} grounds in {wall_s / 60:.1f} min with {workers} workers. A ground "
             "passes when it walks its course without falling and every estimate with both feet "
             "on one slope is within 1 deg.", "",
             "| grounds | pass |", "|---|---:|"]
    for label, test in (
            ("downslopes -3 to -12 deg, every start", lambda r: -12 <= angle(r) <= -3),
            ("downslopes -13 to -15 deg", lambda r: -15 <= angle(r) <= -13),
            ("downslopes -20 deg", lambda r: angle(r) == -20),
            ("uphill +3 to +25 deg, every start", lambda r: 3 <= angle(r) <= 25),
            ("uphill +30 deg", lambda r: angle(r) == 30)):
        lines.append(f"| {label} | {_band(singles, test)} |")
    for kind, label in (("ridge", "ridges (up then down)"), ("valley", "valleys (down then up)"),
                        ("steeper", "down then steeper down")):
        lines.append(f"| {label} | {_band(rows, lambda r, k=kind: r['kind'] == k)} |")
    worst = max(rows, key=lambda r: r["roll_deg"])
    lines += ["", f"Largest support-foot roll relative to the ground under it: "
              f"{worst['roll_deg']:.1f} deg, on "
              f"{' then '.join(f'{a:g} deg from {x:g} m' for x, a in worst['segments'])}"
              f" ({'walked' if worst['success'] else worst['reason'] or 'stopped'})."]
    fails = [r for r in rows if not r["success"]]
    if fails:
        lines += ["", "Failed grounds:", ""]
        lines += [f"- {' then '.join(f'{a:g} deg from {x:g} m' for x, a in r['segments'])}: "
                  f"{r['steps']} steps, {r['reason'] or 'time limit'}" for r in fails[:60]]
        if len(fails) > 60:
            lines.append(f"- ... and {len(fails) - 60} more (sweep.csv)")
    return "\n".join(lines) + "\n"


def heatmap(rows: list[dict], path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    singles = [r for r in rows if r["kind"] == "single"]
    angles = sorted({r["segments"][0][1] for r in singles})
    starts = sorted({r["segments"][0][0] for r in singles})
    grid = np.full((len(angles), len(starts)), np.nan)
    bad_est = np.zeros_like(grid, dtype=bool)
    for r in singles:
        i, j = angles.index(r["segments"][0][1]), starts.index(r["segments"][0][0])
        grid[i, j] = r["steps"] if r["success"] else min(r["steps"], COURSE_STEPS - 1)
        bad_est[i, j] = r["success"] and r["max_err"] > 1.0
    fig, ax = plt.subplots(figsize=(11, 6.5))
    cmap = plt.get_cmap("RdYlGn", COURSE_STEPS + 1)
    im = ax.imshow(grid, aspect="auto", origin="lower", cmap=cmap, vmin=-0.5,
                   vmax=COURSE_STEPS + 0.5, extent=(-0.5, len(starts) - 0.5, -0.5,
                                                    len(angles) - 0.5))
    ys, xs = np.nonzero(bad_est)
    ax.scatter(xs, ys, marker="x", color="k", s=14, label="walked, an estimate > 1 deg off")
    ax.set_xticks(range(0, len(starts), 4), [f"{starts[k]:.2f}" for k in range(0, len(starts), 4)])
    ax.set_yticks(range(len(angles)), [f"{a:g}" for a in angles], fontsize=7)
    ax.set_xlabel("slope start [m]")
    ax.set_ylabel("slope angle [deg]")
    ax.set_title("Hand-tuned controller over single slopes: steps walked of 10 "
                 "(10 = walked the course; fewer = fell there)")
    fig.colorbar(im, ax=ax, label="steps walked", ticks=range(0, COURSE_STEPS + 1))
    if bad_est.any():  # below the axes, clear of the data
        ax.legend(loc="upper right", bbox_to_anchor=(1.0, -0.07), fontsize=8, frameon=False)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--steps", type=int, default=COURSE_STEPS, help="course (table mode)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--sweep", action="store_true", help="the start x angle sweep and ridges")
    ap.add_argument("--out", default="results/sweep", help="folder for the sweep's files")
    ap.add_argument("--replot", metavar="SWEEP_JSON",
                    help="redraw heatmap.png and summary.md in --out from a sweep.json")
    args = ap.parse_args()
    if args.replot:
        data = json.loads(pathlib.Path(args.replot).read_text())
        out = pathlib.Path(args.out)
        heatmap(data["rows"], out / "heatmap.png")
        atomic_write_text(out / "summary.md", summary(data["rows"], data["wall_s"],
                                                      data["workers"]))
        print(f"wrote {out / 'heatmap.png'}, {out / 'summary.md'}")
    elif args.sweep:
        sweep(pathlib.Path(args.out), args.workers)
    else:
        table(args.steps, args.workers)


if __name__ == "__main__":
    main()
