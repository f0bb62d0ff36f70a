"""The per-condition oracle: the best constant gains for each cell, a ceiling for one constant.

    python -m agents.oracle --pool models/constant.json --pool models/constant_strat.json \\
        --progress models/constant_strat.progress.json --out results/oracle

A single constant must serve every cell; an oracle that knows the cell may pick a different
constant for each. The gap between them is the *headroom* that any conditioning on what the
controller knows (a schedule, a learned policy) could at most recover with constants.

How, so that the held-out suite only scores:
1. a pool of constants: the hand-tuned gains (zero), the ``--pool`` files, and each
   generation's best candidate of a search (``--progress``, written by ``agents/search.py``);
2. every pool member walks ``val``; for each cell the member with the most successes there
   (then the highest mean return) is that cell's pick;
3. each cell's pick walks that cell's ``heldout`` episodes. The oracle's heldout success is
   the sum over cells. The pool member that is best on ``val`` overall is the single constant
   it is compared with, on the same heldout episodes.

This is a lower bound on the true per-cell optimum (the pool is finite and 3 val episodes
pick), so the headroom it reports is a lower bound too. Written to ``--out``:
``oracle.json`` (the picks, val and heldout per cell) and ``headroom.md`` (the table).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

import numpy as np

from biped_slope_env.fileio import atomic_write_text
from biped_slope_env.workers import process_pool


def _run(args):
    from agents.constant import ConstantPolicy
    from biped_slope_env.benchmark import run_policy_episode

    action, spec = args
    r = run_policy_episode(ConstantPolicy(action), spec)
    return bool(r["success"]), float(r["return"])


def pool_members(files: list[str], progress: list[str]) -> dict[str, list[float]]:
    members = {"hand-tuned": [0.0] * 6}
    for f in files:
        members[pathlib.Path(f).stem] = json.loads(pathlib.Path(f).read_text())["action"]
    for f in progress:
        for h in json.loads(pathlib.Path(f).read_text()):
            x = np.clip(h["best_x"], -1, 1).tolist()
            members[f"{pathlib.Path(f).name.split('.')[0]}:gen{h['generation']}"] = x
    return members


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pool", action="append", default=[], help="a constant-gains JSON")
    ap.add_argument("--progress", action="append", default=[],
                    help="a search's progress file: each generation's best joins the pool")
    ap.add_argument("--out", default="results/oracle")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    from tqdm import tqdm

    from biped_slope_env.benchmark.stratified import stratified_suite

    members = pool_members(args.pool, args.progress)
    names = list(members)
    val, heldout = stratified_suite("val"), stratified_suite("heldout")
    cells = list(dict.fromkeys(s.cell for s in val))
    t0 = time.time()
    with process_pool(args.workers) as pool:
        jobs = [(members[n], s) for n in names for s in val]
        res = np.array(list(tqdm(pool.map(_run, jobs), total=len(jobs), desc="pool on val")),
                       dtype=float).reshape(len(names), len(val), 2)
        val_cell = {c: np.array([s.cell == c for s in val]) for c in cells}
        picks = {}
        for c, mask in val_cell.items():
            score = [(res[i, mask, 0].sum(), res[i, mask, 1].mean()) for i in range(len(names))]
            picks[c] = names[max(range(len(names)), key=lambda i: score[i])]
        overall = [(res[i, :, 0].mean(), res[i, :, 1].mean()) for i in range(len(names))]
        single = names[max(range(len(names)), key=lambda i: overall[i])]
        # heldout: each cell's pick on that cell, and the single best constant everywhere
        jobs = [(members[picks[s.cell]], s) for s in heldout] + \
            [(members[single], s) for s in heldout]
        out = np.array(list(tqdm(pool.map(_run, jobs), total=len(jobs),
                                 desc="picks on heldout")), dtype=float)
    n = len(heldout)
    oracle_ok, single_ok = out[:n, 0], out[n:, 0]
    table = {}
    for c in cells:
        m = np.array([s.cell == c for s in heldout])
        table[c] = dict(pick=picks[c], val_pick_successes=int(res[names.index(picks[c]),
                                                                  val_cell[c], 0].sum()),
                        n=int(m.sum()), oracle=int(oracle_ok[m].sum()),
                        single=int(single_ok[m].sum()))
    result = dict(pool=members, single_best_on_val=single,
                  val_success={nm: float(res[i, :, 0].mean()) for i, nm in enumerate(names)},
                  heldout_oracle_success=float(oracle_ok.mean()),
                  heldout_single_success=float(single_ok.mean()), cells=table,
                  heldout_records=[dict(cell=s.cell, seed=s.seed, oracle=bool(a), single=bool(b))
                                   for s, a, b in zip(heldout, oracle_ok, single_ok,
                                                      strict=True)],
                  wall_s=time.time() - t0,
                  command=" ".join(["python -m agents.oracle", *sys.argv[1:]]))
    outdir = pathlib.Path(args.out)
    outdir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(outdir / "oracle.json", json.dumps(result, indent=2))
    atomic_write_text(outdir / "headroom.md", headroom_markdown(result))
    print(f"oracle {oracle_ok.mean():.3f} vs single best constant ({single}) "
          f"{single_ok.mean():.3f} on heldout; wrote {outdir}/oracle.json, headroom.md")
    return 0


def headroom_markdown(result: dict) -> str:
    """Per cell: the oracle's pick, its heldout successes and the single constant's."""
    from biped_slope_env.benchmark.stats import paired_bootstrap_ci

    recs = result["heldout_records"]
    d, lo, hi = paired_bootstrap_ci([r["oracle"] for r in recs], [r["single"] for r in recs],
                                    [r["cell"] for r in recs])
    lines = [f"Per-condition oracle (a pool of {len(result['pool'])} constants, picked per cell "
             f"on val) against the single constant best on val "
             f"({result['single_best_on_val']}), on heldout: "
             f"{result['heldout_oracle_success']:.3f} vs {result['heldout_single_success']:.3f}, "
             f"headroom {d:+.3f} [{lo:+.3f}, {hi:+.3f}] (paired bootstrap within cells).", "",
             "| cell | oracle's pick | oracle | single constant | headroom |",
             "|---|---|---:|---:|---:|"]
    for c, t in result["cells"].items():
        lines.append(f"| {c} | {t['pick']} | {t['oracle']}/{t['n']} | {t['single']}/{t['n']} | "
                     f"{t['oracle'] - t['single']:+d} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
