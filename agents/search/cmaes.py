"""Black-box search (CMA-ES) for the contenders: the best constant and the best gain schedule.

    python -m agents.search --kind constant --out models/contenders/constant_strat.json
    python -m agents.search --kind schedule --t-grid 1.0,2.0,3.0 \\
        --out models/contenders/searched_T.json

What makes the result stand out from noise:
- **common random numbers on a fixed stratified set**: every candidate of every generation
  walks the same episodes, the ``train`` role of ``benchmark/stratified.py`` (one per cell and
  the change courses, ``--per-cell``/``--change``), so candidates differ by their gains only;
- **fitness by success first**: the success rate, with the mean return (scaled to well under
  one episode's worth) breaking ties;
- **selection on val, and on val only**: the best candidates of the last two generations and
  CMA-ES's final mean are walked on ``val``; the best there (success, then return) is
  written. ``heldout`` is never touched here.

Every generation is appended to ``<out>.progress.json`` (the search curve) and the optimiser's
state to ``<out>.cma.pkl``; ``--resume`` continues an interrupted search from there.
A constant is a residual action (``agents.policies.constant``); a schedule interpolates one
action per point of ``--t-grid`` over the controller's own gait period
(``agents.policies.schedule``).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import pickle
import sys
import time

import numpy as np

from biped_slope_env.fileio import atomic_path, atomic_write_text
from biped_slope_env.workers import process_pool

RETURN_SCALE = 1e-5  # return's weight in the fitness: ties in success only


def make_policy(kind: str, x, t_grid):
    from agents.policies import ConstantPolicy, SchedulePolicy

    x = np.clip(np.asarray(x, dtype=float), -1.0, 1.0)
    if kind == "constant":
        return ConstantPolicy(x)
    return SchedulePolicy(["step_period_s"], [t_grid], x.reshape(len(t_grid), 6))


def _episode(args) -> tuple[bool, float]:
    from biped_slope_env.benchmark import run_policy_episode

    kind, x, t_grid, spec = args
    policy = make_policy(kind, x, t_grid)
    r = run_policy_episode(policy, spec, env_kwargs=getattr(policy, "env_kwargs", None))
    return bool(r["success"]), float(r["return"])


def score(pool, kind: str, cands, t_grid, specs) -> np.ndarray:
    """(candidates, 2): success rate and mean return of each candidate on ``specs``."""
    jobs = [(kind, np.asarray(c).tolist(), t_grid, s) for c in cands for s in specs]
    res = np.array(list(pool.map(_episode, jobs)), dtype=float).reshape(len(cands), len(specs), 2)
    return res.mean(axis=1)


def _key(sr) -> float:
    return float(sr[0] + RETURN_SCALE * sr[1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--kind", choices=("constant", "schedule"), required=True)
    ap.add_argument("--out", required=True, help="the JSON file to write")
    ap.add_argument("--t-grid", default="1.0,2.0,3.0",
                    help="schedule: gait periods [s] of the table's points (default: %(default)s)")
    ap.add_argument("--generations", type=int, default=6)
    ap.add_argument("--popsize", type=int, default=8)
    ap.add_argument("--sigma", type=float, default=0.4, help="initial step (action units)")
    ap.add_argument("--per-cell", type=int, default=1, help="train episodes per cell")
    ap.add_argument("--change", type=int, default=6, help="train change courses")
    ap.add_argument("--start", default=None,
                    help="a constant-gains JSON to start from (default: the hand-tuned gains)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--resume", action="store_true", help="continue from <out>.cma.pkl")
    args = ap.parse_args(argv)
    import cma
    from tqdm import tqdm

    from biped_slope_env.benchmark.stratified import stratified_suite

    t_grid = [float(v) for v in args.t_grid.split(",")] if args.kind == "schedule" else []
    if args.kind == "schedule" and (len(t_grid) < 2 or sorted(t_grid) != t_grid):
        ap.error("--t-grid needs at least two increasing periods")
    out = pathlib.Path(args.out)
    progress_path = out.with_suffix(".progress.json")
    state_path = out.with_suffix(".cma.pkl")
    train = stratified_suite("train", args.per_cell, args.change)
    dims = 6 * max(1, len(t_grid))
    x0 = np.zeros(6)
    if args.start:
        x0 = np.asarray(json.loads(pathlib.Path(args.start).read_text())["action"], float)
    if args.resume and state_path.exists():
        with open(state_path, "rb") as f:
            es, history = pickle.load(f)
    else:
        opts = {"bounds": [-1, 1], "popsize": args.popsize, "seed": args.seed + 1,
                "verbose": -9}
        es = cma.CMAEvolutionStrategy(np.tile(x0, dims // 6), args.sigma, opts)
        history = []
    t0 = time.time()
    print(f"{args.kind}: {dims} numbers, {len(train)} train episodes per candidate "
          f"(common to all), popsize {args.popsize}", file=sys.stderr)
    with process_pool(args.workers) as pool:
        for gen in tqdm(range(len(history), args.generations), desc="CMA-ES generations"):
            cands = es.ask()
            if gen == 0:
                cands[0] = np.tile(x0, dims // 6)  # the starting point is always scored
            sr = score(pool, args.kind, cands, t_grid, train)
            es.tell(cands, [-_key(r) for r in sr])
            best = int(np.argmax([_key(r) for r in sr]))
            history.append(dict(generation=gen, best_success=float(sr[best, 0]),
                                best_return=float(sr[best, 1]),
                                mean_success=float(sr[:, 0].mean()),
                                start_success=float(sr[0, 0]) if gen == 0 else None,
                                best_x=np.asarray(cands[best]).tolist(),
                                wall_s=time.time() - t0))
            tqdm.write(f"gen {gen}: best train success {sr[best, 0]:.3f} (return "
                       f"{sr[best, 1]:.0f}), mean {sr[:, 0].mean():.3f}")
            with atomic_path(state_path, suffix=".pkl") as tmp, open(tmp, "wb") as f:
                pickle.dump((es, history), f)
            atomic_write_text(progress_path, json.dumps(history, indent=2))
        # selection on val: the last two generations' best and the final mean
        finalists = [h["best_x"] for h in history[-2:]] + \
            [np.asarray(es.result.xfavorite).tolist()]
        val = stratified_suite("val")
        vs = score(pool, args.kind, finalists, t_grid, val)
    pick = int(np.argmax([_key(r) for r in vs]))
    x = np.clip(np.asarray(finalists[pick]), -1, 1)
    meta = dict(method="CMA-ES (pycma) on the stratified train role, common random numbers, "
                       "fitness success then return; selected on val",
                generations=len(history), popsize=args.popsize, train_episodes=len(train),
                val_episodes=len(val), val_success=float(vs[pick, 0]),
                val_return=float(vs[pick, 1]),
                finalists_val_success=vs[:, 0].tolist(), picked=pick, history=history,
                wall_s=time.time() - t0,
                command=" ".join(["python -m agents.search", *sys.argv[1:]]))
    if args.kind == "constant":
        atomic_write_text(out, json.dumps({"action": x.tolist(), **meta}, indent=2))
    else:
        from agents.policies.schedule import write_schedule

        write_schedule(out, ["step_period_s"], [t_grid], x.reshape(len(t_grid), 6), **meta)
    print(f"wrote {out}: val success {vs[pick, 0]:.3f} (finalist {pick} of {len(finalists)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
