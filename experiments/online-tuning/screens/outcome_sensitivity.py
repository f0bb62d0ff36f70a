"""How much does one episode's outcome hang on a nuisance nobody can see? (the online-tuning study, goal 2)

    python benchmarks/outcome_sensitivity.py --policy constant:models/constant_strat.json \\
        --policy models/ppo --cells T1.0-1.6 --workers 2 --out results/sensitivity_fast

Walks each ``val`` episode whose cell contains ``--cells`` again with its friction moved by a
few thousandths (``--offsets``, 0 included: the episode itself), for every policy. An episode
whose variants disagree is one whose success is a coin the benchmark tosses once: a cell of
five such episodes cannot tell two policies apart. Reports per policy the nominal successes,
the successes averaged over the variants, and the episodes whose variants disagree ("mixed"),
all of them and on the rough families (ridge, valley, multi, steep). Writes ``rows.json``
(policy, cell, T, successes per offset) and ``summary.md`` in ``--out``.

Only ``val`` (the development suite) is offered: this measures the benchmark's resolution and
is not a way to look at ``heldout``.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

from tqdm import tqdm

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))  # agents/ at the root

from agents.policies import PolicyError, expand_specs, policy_name, run_job  # noqa: E402
from biped_slope_env.benchmark.stratified import stratified_suite  # noqa: E402
from biped_slope_env.benchmark.suites import with_conditions  # noqa: E402
from biped_slope_env.fileio import atomic_write_text  # noqa: E402
from biped_slope_env.workers import process_pool  # noqa: E402

OFFSETS = (-0.004, -0.002, 0.0, 0.002, 0.004)  # friction offsets [-]: a 0.2-0.5% change
ROUGH = ("ridge", "valley", "multi", "steep")


def summarise(rows: list[dict]) -> dict:
    """Per policy: episodes, nominal successes, mean successes over the variants, mixed ones."""
    out = {}
    for r in rows:
        s = out.setdefault(r["policy"], dict(episodes=0, nominal=0, mean=0.0, mixed=0,
                                              rough=0, mixed_rough=0))
        wins, rough = r["success"], r["cell"].split("|")[0] in ROUGH
        s["episodes"] += 1
        s["nominal"] += wins[r["offsets"].index(0.0)]
        s["mean"] += sum(wins) / len(wins)
        mixed = 0 < sum(wins) < len(wins)
        s["mixed"] += mixed
        s["rough"] += rough
        s["mixed_rough"] += mixed and rough
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", action="append", required=True, help="as evaluate.py's")
    ap.add_argument("--cells", default="T1.0-1.6", help="walk the val cells containing this")
    ap.add_argument("--offsets", default=",".join(map(str, OFFSETS)),
                    help="friction offsets, comma-separated (0 must be among them)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    try:
        offsets = [float(v) for v in args.offsets.split(",")]
    except ValueError:
        ap.error(f"--offsets {args.offsets!r}: expected numbers separated by commas")
    if 0.0 not in offsets:
        ap.error(f"--offsets {args.offsets}: must include 0 (the episode itself)")
    specs = [s for s in stratified_suite("val") if args.cells in s.cell]
    if not specs:
        ap.error(f"--cells {args.cells!r}: no val cell contains it")
    try:  # as evaluate.py: sweep: folders expanded, every policy checked before any episode
        policies = expand_specs(args.policy)
        for p in policies:
            policy_name(p)
    except PolicyError as e:
        ap.error(str(e))
    jobs = [(p, i, d) for p in policies for i in range(len(specs)) for d in offsets]
    work = [(p, with_conditions(specs[i], {"friction": round(specs[i].conditions["friction"] + d,
                                                             4)}), False, False)
            for p, i, d in jobs]
    with process_pool(args.workers) as pool:
        records = list(tqdm(pool.map(run_job, work), total=len(work), desc="episodes"))
    done = {job: int(r["success"]) for job, r in zip(jobs, records, strict=True)}
    rows = []
    for p in policies:
        for i, s in enumerate(specs):
            wins = [done[(p, i, d)] for d in offsets]
            rows.append(dict(policy=p, cell=s.cell, seed=s.seed,
                             step_period_s=s.conditions["step_period_s"], offsets=offsets,
                             success=wins))
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "rows.json", json.dumps(rows, indent=1))
    lines = [f"`val` cells containing `{args.cells}`, friction offsets {offsets}", "",
             "| policy | episodes | nominal successes | mean over the variants | mixed "
             "| mixed on rough ground |", "|---|---:|---:|---:|---:|---:|"]
    for p, s in summarise(rows).items():
        lines.append(f"| {p} | {s['episodes']} | {s['nominal']} | {s['mean']:.1f} | "
                     f"{s['mixed']} | {s['mixed_rough']} of {s['rough']} |")
    atomic_write_text(out / "summary.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
