"""Is a decision at the start of the arc worth learning? How long its gains would hold (the online-tuning study)

    python benchmarks/arc_decisions.py --constant models/constant_strat.json --per-cell 1 \\
        --generation 915 --workers 2 --out results/arc_decisions

the online-tuning study lists, beside one decision per gait step, an optional second one "at the start of the
arc" (``BipedSlope-v0(decision="arc")``): when an early toe or heel contact starts the arched
reference (Eq. 13-18), the policy may retune the gains for the rest of the step. Before PPO is
trained on it, this measures what such a decision could act on: walking fresh ``train``-role
draws (never ``val`` or ``heldout``) with fixed gains, for every step, whether it had an arc
decision and how long that decision's gains would hold (from the decision to the landing), by
terrain family and gait-period band. A lever whose decision holds for a few control periods
is one PPO cannot use, however it is trained.

Writes ``steps.json`` (one row per landed step) and ``summary.md`` in ``--out``.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np
from tqdm import tqdm

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # agents/ at the root

from biped_slope_env.benchmark.stratified import stratified_suite  # noqa: E402
from biped_slope_env.fileio import atomic_write_text  # noqa: E402
from biped_slope_env.workers import process_pool  # noqa: E402

EDGES_S = (1.6, 2.3)  # the stratified suites' gait-period bands [s]
BANDS = ("T1.0-1.6", "T1.6-2.3", "T2.3-3.0")


def arc_steps(args) -> list[dict]:
    """One episode with fixed gains under ``decision="arc"``: per landed step, the time from
    its arc decision (if any) to its landing, and the step's own duration [s]."""
    import gymnasium as gym

    action, spec = args
    env = gym.make("BipedSlope-v0", decision="arc", **spec.conditions)
    env.reset(seed=spec.seed, options={"terrain": spec.terrain})
    sim = env.unwrapped.sim
    rows, t_arc, t_prev = [], None, 0.0
    while True:
        *_, term, trunc, info = env.step(np.asarray(action, np.float32))
        landed = len(sim.walker.records) > len(rows)
        if info["phase"] == "arc" and not landed:
            t_arc = sim.plant.data.time
        if landed:
            t_land = sim.walker.records[-1].t_land_s
            rows.append(dict(cell=spec.cell, t_period_s=spec.conditions.get("step_period_s"),
                             arc=t_arc is not None, hold_s=None if t_arc is None
                             else max(0.0, t_land - t_arc), step_s=t_land - t_prev))
            t_arc, t_prev = None, t_land
        if term or trunc:
            env.close()
            return rows


def summarise(rows: list[dict]) -> str:
    def line(name, rs):
        holds = np.array([r["hold_s"] for r in rs if r["arc"]])
        share = np.array([r["hold_s"] / r["step_s"] for r in rs if r["arc"] and r["step_s"] > 0])
        if not len(holds):
            return f"| {name} | {len(rs)} | 0 | | | |"
        q10, q50, q90 = np.quantile(holds, [0.1, 0.5, 0.9])
        return (f"| {name} | {len(rs)} | {len(holds)} ({100 * len(holds) / len(rs):.0f}%) | "
                f"{1000 * q50:.0f} ms [{1000 * q10:.0f}, {1000 * q90:.0f}] | "
                f"{100 * np.mean(holds > 0.2):.0f}% | {100 * np.median(share):.1f}% |")

    lines = ["| steps of | steps | with an arc decision | its gains hold, median [10%, 90%] | "
             "holding > 0.2 s | median share of the step |", "|---|---:|---:|---:|---:|---:|",
             line("all", rows)]
    for key in ("family", "band"):
        groups: dict[str, list] = {}
        for r in rows:
            t = r["t_period_s"]
            g = r["cell"].split("|")[0] if key == "family" else \
                "T unknown" if t is None else BANDS[int(np.searchsorted(EDGES_S, t, "right"))]
            groups.setdefault(g, []).append(r)
        lines += [line(g, rs) for g, rs in groups.items()]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--constant", default="models/constant_strat.json",
                    help="fixed gains to walk with (constant-gains JSON), or 'hand-tuned'")
    ap.add_argument("--per-cell", type=int, default=1, help="train-role draws per cell")
    ap.add_argument("--change", type=int, default=8, help="change courses")
    ap.add_argument("--patch", type=int, default=8, help="friction-patch courses")
    ap.add_argument("--generation", type=int, default=915,
                    help="the train-role draw (a fresh one, never a search's)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="results/arc_decisions")
    args = ap.parse_args(argv)
    if args.constant == "hand-tuned":
        action = [0.0] * 6
    else:
        try:
            action = json.loads(pathlib.Path(args.constant).read_text())["action"]
        except (OSError, ValueError, KeyError) as e:
            raise SystemExit(f"error: --constant {args.constant}: {e}") from None
    specs = stratified_suite("train", per_cell=args.per_cell, change=args.change,
                             patch=args.patch, generation=args.generation)
    with process_pool(args.workers) as pool:
        rows = [r for ep in tqdm(pool.map(arc_steps, [(action, s) for s in specs]),
                                 total=len(specs), desc="episodes") for r in ep]
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "steps.json", json.dumps(rows))
    text = summarise(rows)
    atomic_write_text(out / "summary.md", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
