"""Choose the selector (``agents.policies.selector``) on train-role draws.

    python -m agents.search.selector --out models/contenders/selector.json --workers 2

Each candidate gain set walks the same train-role episodes (``stratified_suite("train",
generation=GENERATION)``, sized by ``--per-cell``, ``--change`` and ``--patch``: common random
numbers). An episode belongs to the bin of its T band and its payload (light below
``LOAD_EDGE_KG``, heavy above; a changing course by the payload it starts with). In each bin
the candidate that walks the most is chosen, ties going to the earlier in ``CANDIDATES``. The
file records every candidate's successes per bin, the draws and the budget; the selector acts
on its load estimate (the contextual schedule's), the bins on the true payload it was chosen
on. ``--val-check`` then holds it to every candidate on ``val``, band by band.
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
    ap.add_argument("--val-check", default=None, metavar="EPISODES_JSON",
                    help="no walks: read an evaluate.py episodes.json of val walked by the "
                         "selector in --out and every candidate; in each T band where a "
                         "candidate walks more than the selector, both of the band's bins take "
                         "val's best there (ties to the earlier candidate), and the file says so")
    args = ap.parse_args(argv)
    if args.val_check:
        return val_check(pathlib.Path(args.out), pathlib.Path(args.val_check))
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


def val_check(path: pathlib.Path, episodes: pathlib.Path) -> int:
    """The rule of ``--val-check`` applied to the selector file at ``path``."""
    from agents.policies import policy_name

    data = json.loads(path.read_text())
    eps = json.loads(episodes.read_text())
    me = policy_name(f"selector:{path}")
    names = {policy_name(c): c for c in data["candidates"]}
    bands = ("T1.0-1.6", "T1.6-2.3", "T2.3-3.0")
    walked = {p: [0] * len(bands) for p in [me, *names]}
    for e in eps:
        b = e["cell"].split("|")[1] if "|" in e["cell"] else None
        if b in bands and e["policy"] in walked:
            walked[e["policy"]][bands.index(b)] += int(e["success"])
    if any(e["slope_set"] != "val" for e in eps) or len(walked) != len(names) + 1:
        raise SystemExit(f"error: {episodes} must hold val walked by {me} and every candidate")
    changes = []
    for t, band in enumerate(bands):
        best = max(names, key=lambda n, t=t: (walked[n][t], -list(names).index(n)))
        if walked[best][t] > walked[me][t]:
            changes.append({"band": band, "selector": walked[me][t], "to": names[best],
                            "walks": walked[best][t]})
            data["choices"][t] = [names[best], names[best]]
    data["val_check"] = {"episodes": str(episodes), "walked_per_band": walked,
                         "bands": list(bands), "changes": changes}
    atomic_write_text(path, json.dumps(data, indent=2) + "\n")
    for c in changes:
        print(f"{c['band']}: the selector walked {c['selector']}, {c['to']} {c['walks']}: "
              f"the band takes {c['to']}")
    return 0


if __name__ == "__main__":
    sys.exit(exit_on_interrupt(main, "agents.search.selector", "nothing written"))
