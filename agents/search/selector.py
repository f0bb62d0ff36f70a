"""Choose the selector (``agents.policies.selector``) on train-role draws.

    python -m agents.search.selector --out models/contenders/selector.json --workers 2

Each candidate gain set walks the same train-role episodes (``stratified_suite("train",
generation=GENERATION)``, sized by ``--per-cell``, ``--change`` and ``--patch``: common random
numbers). An episode belongs to the bin of its T band and its payload (light below
``LOAD_EDGE_KG``, heavy above; a changing course by the payload it starts with). In each bin
the candidate that walks the most is chosen, ties going to the earlier in ``CANDIDATES``. The
file records every candidate's successes per bin, the draws and the budget; the selector acts
on its load estimate (the contextual schedule's), the bins on the true payload it was chosen
on.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

from agents.harness.workers import exit_on_interrupt, map_jobs, progress_bar
from agents.policies import walks
from biped_slope_env.fileio import atomic_write_text

CANDIDATES = ("baseline", "constant:models/contenders/constant_ipop.json",
              "constant:models/contenders/constant.json",
              "constant:models/contenders/constant_strat.json",
              "schedule:models/contenders/rule_T2.json",
              "schedule:models/contenders/searched_T.json",
              "schedule:models/contenders/context.json")
T_EDGES_S = (1.6, 2.3)  # the benchmark's T bands: 1.0-1.6, 1.6-2.3, 2.3-3.0 s
LOAD_EDGE_KG = 1.75  # between the payload bands (0-1 and 2.5-5 kg)
GENERATION = 700  # the train-role draw the selector is chosen on (no search uses it)


def bin_of(spec) -> tuple[int, int]:
    t, payload = spec.conditions["step_period_s"], spec.conditions.get("payload_kg", 0.0)
    return int(sum(t >= e for e in T_EDGES_S)), int(payload >= LOAD_EDGE_KG)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="the selector's JSON file")
    ap.add_argument("--per-cell", type=int, default=3, help="train episodes per static cell")
    ap.add_argument("--change", type=int, default=18, help="change courses")
    ap.add_argument("--patch", type=int, default=18, help="friction-patch courses")
    ap.add_argument("--load-estimator", default="models/contenders/context.json",
                    help="a file whose load_estimator the selector uses (default: the "
                         "contextual schedule's)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    from biped_slope_env.benchmark.stratified import stratified_suite

    t0 = time.time()
    specs = stratified_suite("train", per_cell=args.per_cell, change=args.change,
                             patch=args.patch, generation=GENERATION)
    jobs = [(c, s, False, False) for c in CANDIDATES for s in specs]
    with progress_bar(len(jobs), "walks") as bar:
        walked = map_jobs(walks, jobs, args.workers, progress=bar.update)
    n_bins = (len(T_EDGES_S) + 1, 2)
    counts = {c: [[0, 0] for _ in range(n_bins[0])] for c in CANDIDATES}
    sizes = [[0, 0] for _ in range(n_bins[0])]
    for (c, s, _, _), ok in zip(jobs, walked, strict=True):
        t, load = bin_of(s)
        counts[c][t][load] += int(ok)
        if c == CANDIDATES[0]:
            sizes[t][load] += 1
    choices = [[max(CANDIDATES, key=lambda c, t=t, k=k: (counts[c][t][k],
                                                       -CANDIDATES.index(c)))
                for k in range(2)] for t in range(n_bins[0])]
    estimator = json.loads(pathlib.Path(args.load_estimator).read_text())["load_estimator"]
    out = {"kind": "selector", "t_edges_s": list(T_EDGES_S), "load_edge_kg": LOAD_EDGE_KG,
           "choices": choices, "load_estimator": estimator,
           "candidates": list(CANDIDATES), "episodes_per_bin": sizes,
           "successes_per_bin": counts,
           "draws": {"role": "train", "generation": GENERATION, "per_cell": args.per_cell,
                     "change": args.change, "patch": args.patch},
           "budget_episodes": len(jobs), "wall_s": time.time() - t0,
           "command": " ".join(["python -m agents.search.selector", *sys.argv[1:]])}
    atomic_write_text(pathlib.Path(args.out), json.dumps(out, indent=2) + "\n")
    for t, row in enumerate(choices):
        print(f"T bin {t}: light {row[0]}, heavy {row[1]}")
    print(f"wrote {args.out} ({len(jobs)} walks, {out['wall_s'] / 60:.1f} min)")
    return 0


if __name__ == "__main__":
    sys.exit(exit_on_interrupt(main, "agents.search.selector", "nothing written"))
