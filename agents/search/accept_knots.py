"""A searched schedule's knots accepted one by one against the constant it contains.

    python -m agents.search.accept_knots --schedule models/contenders/context2.json \\
        --constant models/contenders/constant_ipop.json --out models/contenders/context2.json

The schedule and the constant walk the selection suite (``select``). Each T knot owns the
episodes whose T is nearer to it than to any other knot. A knot whose schedule walks fewer of
its episodes than the constant takes the constant's action at every load and slope grid point.
The schedule then never falls below the constant at its knots on the selection suite, and
between two knots it interpolates their actions. The file gains ``acceptance``: per knot, its
episodes, both counts and whether it was kept.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

from agents.harness.workers import exit_on_interrupt, map_jobs, progress_bar
from agents.policies import walks
from biped_slope_env.fileio import atomic_write_text


def knot_of(t: float, knots) -> int:
    return int(np.argmin([abs(t - k) for k in knots]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--schedule", required=True, help="the searched schedule's JSON")
    ap.add_argument("--constant", required=True, help="the constant it starts from")
    ap.add_argument("--out", required=True)
    ap.add_argument("--suite", default="select", help="the selection suite (default: select)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    from biped_slope_env.benchmark import suites

    data = json.loads(pathlib.Path(args.schedule).read_text())
    constant = np.asarray(json.loads(pathlib.Path(args.constant).read_text())["action"])
    knots = data["grid"][data["inputs"].index("step_period_s")]
    specs = suites.suite(args.suite, 1)
    policies = [f"schedule:{args.schedule}", f"constant:{args.constant}"]
    jobs = [(p, s, False, False) for p in policies for s in specs]
    with progress_bar(len(jobs), "walks") as bar:
        walked = map_jobs(walks, jobs, args.workers, progress=bar.update)
    n = len(specs)
    per = {k: {"episodes": 0, "schedule": 0, "constant": 0} for k in range(len(knots))}
    for i, s in enumerate(specs):
        k = per[knot_of(s.conditions["step_period_s"], knots)]
        k["episodes"] += 1
        k["schedule"] += int(walked[i])
        k["constant"] += int(walked[n + i])
    table = np.asarray(data["actions"], dtype=float).reshape(len(knots), -1, 6)
    for i, k in per.items():
        k["kept"] = k["schedule"] >= k["constant"]
        if not k["kept"]:
            table[i] = constant  # at every load and slope grid point
    data["actions"] = table.reshape(-1, 6).tolist()
    data["acceptance"] = {"suite": args.suite, "constant": args.constant,
                          "knots_s": list(knots),
                          "per_knot": [per[i] for i in range(len(knots))],
                          "command": " ".join(["python -m agents.search.accept_knots",
                                               *sys.argv[1:]])}
    atomic_write_text(pathlib.Path(args.out), json.dumps(data, indent=2) + "\n")
    for i, k in per.items():
        print(f"knot {knots[i]:g} s: {k['schedule']}/{k['episodes']} against the constant's "
              f"{k['constant']}: {'kept' if k['kept'] else 'the constant'}")
    return 0


if __name__ == "__main__":
    sys.exit(exit_on_interrupt(main, "agents.search.accept_knots", "nothing written"))
