"""Do the changing courses of a design leave the outcome to the gains? On fresh train-role draws.

    python experiments/contenders-and-heldout/screens/design_check.py --design 2 --n 48 \
        --out experiments/contenders-and-heldout/data/design2.json

For ``--n`` change and ``--n`` patch courses of a design, every policy of ``--policy`` walks
each course; a course is decided by the gains when some policy walks it and some does not,
lost to all when none does.
"""

from __future__ import annotations

import argparse
import collections
import json
import pathlib
import sys

import numpy as np

from agents.policies import run_job
from biped_slope_env.benchmark.stratified import draw_episode
from biped_slope_env.workers import map_jobs

POLICIES = ["baseline", "constant:models/contenders/constant_strat.json",
            "constant:models/contenders/constant.json", "schedule:models/contenders/rule_T2.json",
            "models/ppo"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--design", type=int, default=2)
    ap.add_argument("--n", type=int, default=48)
    ap.add_argument("--generation", type=int, default=31_000)
    ap.add_argument("--policy", action="append", default=None)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    policies = args.policy or POLICIES
    rng = np.random.default_rng([args.generation, args.design])
    specs = [draw_episode(rng, 1.0, 0.0, design=args.design) for _ in range(args.n)] + \
        [draw_episode(rng, 0.0, 1.0, design=args.design) for _ in range(args.n)]
    jobs = [(p, s, False, False) for s in specs for p in policies]
    res = map_jobs(run_job, jobs, args.workers)
    table = collections.defaultdict(list)
    for (p, s, _, _), r in zip(jobs, res, strict=True):
        table[(s.cell, s.seed)].append({"policy": p, "success": r["success"],
                                        "steps": r["steps"], "fall": r["fall_reason"]})
    summary = {}
    for cell in ("change", "patch"):
        rows = [v for (c, _), v in table.items() if c == cell]
        walked = [sum(x["success"] for x in v) for v in rows]
        summary[cell] = {"courses": len(rows), "walked_by_none": sum(w == 0 for w in walked),
                         "walked_by_all": sum(w == len(policies) for w in walked),
                         "decided_by_the_gains": sum(0 < w < len(policies) for w in walked),
                         "per_policy": {p: sum(x["success"] for v in rows for x in v
                                               if x["policy"] == p) for p in policies},
                         "last_step_of_falls_by_none": collections.Counter(
                             max(x["steps"] for x in v) for v, w in zip(rows, walked,
                                                                         strict=True) if w == 0)}
    out = {"design": args.design, "generation": args.generation, "policies": policies,
           "summary": summary,
           "courses": [{"cell": c, "seed": sd, "runs": v} for (c, sd), v in table.items()]}
    pathlib.Path(args.out).write_text(json.dumps(out, indent=1, default=int))
    print(json.dumps(summary, indent=1, default=int))
    return 0


if __name__ == "__main__":
    sys.exit(main())
