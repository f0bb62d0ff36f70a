"""Reproduce the paper's numerical result: flat ground, then an unknown +7.18° from 0.22 m.

    python -m biped_slope_env.paper --out figures/

walks the baseline controller for ``--steps`` steps, prints the per-step slope estimates against
the ground truth, and writes Figures 7, 9, 10 and 11 as PNGs.
"""

from __future__ import annotations

import argparse
import sys

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from .params import DEFAULT_PARAMS
from .plots import save_paper_figures
from .simulation import run_episode
from .terrain import parse_terrain


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m biped_slope_env.paper",
        description="Run the paper's case with the hand-tuned controller and write its figures.")
    ap.add_argument("--out", default="figures",
                    help="folder for the PNG figures (default: %(default)s)")
    ap.add_argument("--steps", type=int, default=10, help="steps to walk (default: %(default)s)")
    ap.add_argument("--terrain", default="0.22:7.18",
                    help="ground as x_start_m:angle_deg pairs, comma separated "
                         "(default: the paper's %(default)s)")
    args = ap.parse_args(argv)
    terrain = parse_terrain(args.terrain)
    console = Console()
    with console.status(f"walking {args.steps} steps on {terrain} ..."):
        sim, log = run_episode(DEFAULT_PARAMS, terrain, steps=args.steps, record_every=20)
    table = Table(title=escape(f"Slope estimates on {terrain} (the controller never sees the "
                               "ground)"))
    for col in ("step", "landed x [m]", "estimate [deg]", "true [deg]", "error [deg]",
                "both feet on slope", "support slip [mm]"):
        table.add_column(escape(col), justify="right")  # "[m]" would be read as markup
    for t in log.truth:
        table.add_row(str(t.step), f"{t.landed_x_m:.3f}", f"{t.estimate_deg:.2f}",
                      f"{t.true_deg:.2f}", f"{t.error_deg:+.2f}", "yes" if t.both_on_slope else "",
                      f"{1000 * t.support_slip_m:.2f}")
    console.print(table)
    status = f"FELL ({log.fall_reason})" if log.fallen else "no fall"
    console.print(f"{log.steps} steps in {sim.plant.time:.1f} s simulated, {status}")
    for path in save_paper_figures(log, terrain, args.out):
        console.print(f"wrote {escape(str(path))}")
    return 1 if log.fallen else 0


if __name__ == "__main__":
    sys.exit(main())
