"""The baseline controller over single slopes: the table in the README.

    python benchmarks/slope_range.py [--steps 8] [--workers 2]

For each slope (starting at 0.22 m, unknown to the controller): steps walked, fall, and the
slope estimate's error at every landing where both feet stand on the slope.
"""

from __future__ import annotations

import argparse

import numpy as np

from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.run import run_episode
from biped_slope_env.terrain import Terrain
from biped_slope_env.workers import process_pool

ANGLES = (0.0, 3.0, 5.0, 7.18, 10.0, 15.0, 20.0, -3.0, -5.0, -7.18, -10.0)


def one(args):
    angle, steps = args
    segs = [] if angle == 0 else [(0.22, angle)]
    sim, log = run_episode(DEFAULT_PARAMS, Terrain(segs), steps=steps)
    on = [t.error_deg for t in log.truth if t.both_on_slope or angle == 0]
    slip = max((t.support_slip_m for t in log.truth), default=float("nan"))
    return dict(angle=angle, steps=log.steps, fallen=log.fallen, reason=log.fall_reason,
                n_est=len(on), max_err=max(map(abs, on)) if on else float("nan"),
                mean_err=float(np.mean(on)) if on else float("nan"), slip_mm=1000 * slip,
                sat=log.saturated_ticks / max(1, log.ticks))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--steps", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    with process_pool(args.workers) as ex:
        rows = list(ex.map(one, [(a, args.steps) for a in ANGLES]))
    print("| slope [deg] | steps | fall | estimates on slope | max abs error [deg] | "
          "mean error [deg] | max support slip [mm/step] | saturated ticks |")
    print("|---:|---:|:---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['angle']:+.2f} | {r['steps']} | {r['reason'] if r['fallen'] else 'no'} | "
              f"{r['n_est']} | {r['max_err']:.2f} | {r['mean_err']:+.2f} | {r['slip_mm']:.1f} | "
              f"{100 * r['sat']:.2f}% |")


if __name__ == "__main__":
    main()
