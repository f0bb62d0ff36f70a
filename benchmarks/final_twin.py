"""The final suite's part beyond the training ranges, probed on its twin (never on it).

    python benchmarks/final_twin.py [--every 4] [--workers 2] [--out F.json] \
        [--policy baseline --policy constant:models/contenders/constant_ipop.json ...]

``final.ood_suite(seed=TWIN_SEED)`` has the part's design and sizes from other seeds. Its
first variant of every ``--every``-th episode is walked by each ``--policy`` (default: the
hand-tuned gains and the contenders). The report, per kind of the part: each policy's
successes, and whether some gain set walks it (the part asks for conditions the controller can
still walk with some gains); and the seconds per walk, with the whole suite's walk on
``--workers`` workers extrapolated from them and from the in-distribution part's size.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time
from collections import defaultdict

TWIN_SEED = 59_100
DEFAULT_POLICIES = ("baseline", "constant:models/contenders/constant_ipop.json",
                    "schedule:models/contenders/rule_T2.json",
                    "schedule:models/contenders/context.json")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", action="append", default=None,
                    help="a policy spec as evaluate.py takes it (repeatable; default: the "
                         "hand-tuned gains and the contenders)")
    ap.add_argument("--every", type=int, default=4, help="walk every N-th episode of the twin")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="also write the report to this JSON file")
    args = ap.parse_args(argv)
    from agents.harness.workers import map_jobs, progress_bar
    from agents.policies import run_job
    from biped_slope_env.benchmark.final import OOD, final_suite, ood_suite

    policies = args.policy or list(DEFAULT_POLICIES)
    twin = ood_suite(seed=TWIN_SEED)
    first = [s for i, s in enumerate(twin) if i % OOD["variants"] == 0][::args.every]
    jobs = [(p, s, False, False) for p in policies for s in first]
    t0 = time.perf_counter()
    with progress_bar(len(jobs), "walks") as bar:
        records = map_jobs(run_job, jobs, args.workers, progress=bar.update)
    wall = time.perf_counter() - t0
    walked: dict = defaultdict(lambda: defaultdict(int))
    for (p, s, _, _), rec in zip(jobs, records, strict=True):
        kind = s.cell.split("|")[0].removeprefix("ood:")
        walked[kind][p] += int(rec["success"])
    per_kind = len(first) // len(walked)
    n_final = len(final_suite(seed=TWIN_SEED))
    per_walk = wall * args.workers / len(jobs)
    report = {
        "twin_seed": TWIN_SEED, "episodes_per_kind": per_kind, "policies": policies,
        "successes": {k: dict(v) for k, v in walked.items()},
        "walked_by_some_gains": {k: max(v.values()) > 0 for k, v in walked.items()},
        "seconds_per_walk": per_walk, "workers": args.workers,
        "final_suite_walks": n_final,
        "final_suite_minutes_at_this_rate": n_final * per_walk / args.workers / 60,
    }
    print(json.dumps(report, indent=1))
    if args.out:
        pathlib.Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
