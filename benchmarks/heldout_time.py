"""How long one policy takes to walk the held-out suite, timed on its twin (never on it).

    python benchmarks/heldout_time.py [--policy models/ppo] [--every 40] [--every-val 5] \
        [--out F.json]

``stratified.heldout_suite(seed=59_000)`` has the held-out suite's design and sizes from other
seeds. Every ``--every``-th walk of the twin and every ``--every-val``-th episode of ``val`` are
walked by ``--policy`` in this process, alternating (so both meet the same machine load), and
timed. The report: seconds per walk of each, their ratio, and the twin's whole walk on N
workers as (twin walks) x (seconds per twin walk) / N. The ratio is what carries over to
another machine or load: multiply by a ``val`` walk timed there (``evaluate.py`` writes
``wall_s`` in ``manifest.json``).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]  # models/ live in the checkout

TWIN_SEED = 59_000


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", default="models/ppo")
    ap.add_argument("--every", type=int, default=40, help="walk every N-th walk of the twin")
    ap.add_argument("--every-val", type=int, default=5, help="walk every N-th val episode")
    ap.add_argument("--workers", type=int, default=2, help="the workers to extrapolate to")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    from agents.policies import run_job
    from biped_slope_env.benchmark.stratified import heldout_suite, stratified_suite

    twin = heldout_suite(seed=TWIN_SEED)
    val = stratified_suite("val")
    a, b = twin[::args.every], val[::args.every_val]
    run_job((args.policy, a[0], False, False))  # load and compile outside the timing
    times = {"twin": [], "val": []}
    ok = {"twin": 0, "val": 0}
    for i in range(max(len(a), len(b))):
        for name, specs in (("twin", a), ("val", b)):
            if i < len(specs):
                t0 = time.perf_counter()
                ok[name] += run_job((args.policy, specs[i], False, False))["success"]
                times[name].append(time.perf_counter() - t0)
    per = {k: sum(v) / len(v) for k, v in times.items()}
    out = dict(policy=args.policy, every=args.every, every_val=args.every_val,
               twin_walks=len(twin),
               sampled={k: len(v) for k, v in times.items()},
               success={k: ok[k] / len(times[k]) for k in ok},
               seconds_per_walk=per, ratio_twin_to_val=per["twin"] / per["val"],
               workers=args.workers,
               twin_minutes=len(twin) * per["twin"] / args.workers / 60)
    print(json.dumps(out, indent=1))
    if args.out:
        pathlib.Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
