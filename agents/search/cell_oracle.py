"""The per-cell oracle: the best constant gains for each cell, searched by CMA-ES on that cell.

    python -m agents.search.cell_oracle --cells change patch --budget 1000 --select 48 \\
        --start models/contenders/constant_ipop.json --out models/contenders/oracle
    python -m agents.search.cell_oracle --budget 120 --select 16 \\
        --start models/contenders/constant_ipop.json --out models/contenders/oracle
    python -m agents.search.cell_oracle --walk final \\
        --single models/contenders/constant_ipop.json --out models/contenders/oracle

A single constant must serve every cell; an oracle told the cell (ground truth: the terrain
family, the T band, the payload band) may use a different constant in each. On the ``change``
and ``patch`` courses it is the best constant for a whole changing course, which only gains
that change along the course can beat (goal (c), ``agents.analysis.goals``). Per cell:

1. **search**: CMA-ES (pycma) from ``--start`` over the six actions, ``--budget`` episodes of
   the cell's own fresh ``train``-role draws (``cmaes.generation_draw(..., cell)``, the second
   changing-course design), new each generation, every candidate of a generation on the same
   ones (``--restarts`` IPOP restarts share the budget);
2. **selection**: the start and each run's final mean and best late candidate walk ``--select``
   more fresh draws of the cell (a stream no generation uses); the best there is the pick,
   ties going to the start.

``picks.json`` in ``--out`` gets each cell as it is done (budget and selection episodes, the
finalists' scores, the pick); a cell's optimiser state is ``<cell>.cma.pkl`` until then, so an
interrupted search continues where it stopped. The picks are a lower bound on each cell's
best constant (a finite search), so the oracle is too.

``--walk SUITE`` walks each episode of a stratified suite (``dev``, ``dev2`` or ``final``) in
``--cells`` (default: all) with its cell's pick and with ``--single``, writing
``oracle_<SUITE>.json`` (``records``: cell, seed, group, ``oracle``, ``single``), which
``agents.analysis.goals --oracle`` reads; the suite's cells it does not hold (no pick yet, or
not asked for) are listed (``cells_not_walked``). A cell already in that file is not walked
again (``final`` is walked once): a later walk of other cells is merged into it.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import pickle
import sys
import time

import numpy as np

from agents.harness.workers import exit_on_interrupt, map_jobs, progress_bar
from agents.search import cmaes
from biped_slope_env.fileio import atomic_path, atomic_write_text

SELECT_GENERATION = 1_000_000  # the selection draws' stream: no search reaches this generation


def _safe(cell: str) -> str:
    return cell.replace("|", "_")


def search_cell(cell: str, x0, args, outdir: pathlib.Path) -> dict:
    """One cell's search and selection (resumed from ``<cell>.cma.pkl`` if there is one)."""
    state = outdir / f"{_safe(cell)}.cma.pkl"
    if state.exists():
        with open(state, "rb") as f:
            search = pickle.load(f)
    else:
        search = cmaes.Search("constant", x0, args.sigma, args.popsize, args.budget,
                              args.restarts, args.seed, cell=cell)
    while not search.done():
        h = search.step(args.episodes, None, args.workers, args.address)
        print(f"{cell}: gen {h['generation']} best {h['best_success']:.2f} mean "
              f"{h['mean_success']:.2f} ({search.used}/{args.budget})", file=sys.stderr)
        with atomic_path(state, suffix=".pkl") as tmp, open(tmp, "wb") as f:
            pickle.dump(search, f)
    finalists = [dict(run=-1, what="the start", x=search.x0.tolist()), *search.finalists]
    specs = cmaes.generation_draw(args.seed, SELECT_GENERATION, args.select, cell)
    sr = cmaes.score("constant", [f["x"] for f in finalists], None, specs, args.workers,
                     args.address)
    keys = [cmaes.key(r) for r in sr]
    pick = int(np.argmax(keys))  # the first best: the start on a tie
    for f, r in zip(finalists, sr, strict=True):
        f.update(select_success=float(r[0]), select_return=float(r[1]))
    return dict(action=np.clip(finalists[pick]["x"], -1, 1).tolist(),
                picked=finalists[pick]["what"], budget_episodes=search.used,
                select_episodes=len(specs) * len(finalists),
                generations=search.generation, restarts=search.run, fresh_draws=True,
                search_best=[h["best_success"] for h in search.history],
                finalists=[{k: v for k, v in f.items() if k != "x"} for f in finalists])


def walk(suite: str, picks: dict, single, args, outdir: pathlib.Path,
         walked: dict | None = None) -> dict:
    """Every episode of ``suite`` in ``args.cells`` (all if None) walked with its cell's pick and
    with the single constant; ``walked``, an earlier walk's result, keeps its cells, which are
    not walked again (``final`` is walked once), and the two are merged."""
    from biped_slope_env.benchmark import suites

    walked = walked or dict(records=[], cells={})
    if walked.get("single", args.single) != args.single:
        raise SystemExit(f"error: the earlier walk of {suite} has --single {walked['single']}, "
                         f"not {args.single}: a walk compares with one constant")
    specs = suites.suite(suite, 1)  # a fixed suite: its own episodes
    suite_cells = {s.cell for s in specs}
    wanted = set(args.cells) if args.cells else suite_cells
    if wanted - suite_cells:
        raise SystemExit(f"error: no cells {', '.join(sorted(wanted - suite_cells))} in {suite}: "
                         "see stratified.cells()")
    missing = sorted(wanted - set(picks))
    todo = wanted & set(picks) - set(walked["cells"])
    if not todo:
        raise SystemExit(f"error: nothing to walk on {suite}: every cell asked for is walked "
                         f"already ({outdir}/oracle_{suite}.json) or has no pick yet")
    if missing:  # walked where there are picks (goal (c) reads the changing courses only)
        print(f"no pick for {len(missing)} cells of {suite}: their episodes are left out",
              file=sys.stderr)
    specs = [s for s in specs if s.cell in todo]
    jobs = [("constant", picks[s.cell]["action"], None, s) for s in specs] + \
        [("constant", list(single), None, s) for s in specs]
    with progress_bar(len(jobs), f"picks on {suite}") as bar:
        res = np.array(map_jobs(cmaes._episode, jobs, args.workers, progress=bar.update,
                                address=args.address), dtype=float)
    n = len(specs)
    orc, one = res[:n, 0].astype(bool), res[n:, 0].astype(bool)
    cells = dict(walked["cells"])
    for c in dict.fromkeys(s.cell for s in specs):
        m = np.array([s.cell == c for s in specs])
        cells[c] = dict(picked=picks[c]["picked"], n=int(m.sum()), oracle=int(orc[m].sum()),
                        single=int(one[m].sum()))
    records = walked["records"] + [
        dict(cell=s.cell, seed=s.seed, oracle=bool(a), single=bool(b),
             **({"group": s.group} if s.group else {}))
        for s, a, b in zip(specs, orc, one, strict=True)]
    command = " ".join(["python -m agents.search.cell_oracle", *sys.argv[1:]])
    return dict(suite=suite, single=args.single,
                cells_not_walked=sorted(suite_cells - set(cells)),
                oracle_success=float(np.mean([r["oracle"] for r in records])),
                single_success=float(np.mean([r["single"] for r in records])),
                budget_episodes=sum(picks[c]["budget_episodes"] + picks[c]["select_episodes"]
                                    for c in cells),
                cells=cells, records=records,
                commands=[*walked.get("commands", [walked["command"]] if "command" in walked
                                      else []), command])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="the oracle's folder (picks.json, states)")
    ap.add_argument("--cells", nargs="+", default=None,
                    help="the cells to search, or with --walk to walk (default: every cell, "
                         "stratified.cells())")
    ap.add_argument("--budget", type=int, default=120,
                    help="search episodes per cell (default: %(default)s)")
    ap.add_argument("--episodes", type=int, default=6,
                    help="fresh episodes per generation (default: %(default)s)")
    ap.add_argument("--popsize", type=int, default=6, help="CMA-ES population")
    ap.add_argument("--restarts", type=int, default=0, help="IPOP restarts")
    ap.add_argument("--sigma", type=float, default=0.2, help="initial step (action units)")
    ap.add_argument("--select", type=int, default=16,
                    help="fresh episodes each finalist walks for the pick (default: %(default)s)")
    ap.add_argument("--start", default=None, help="a constant-gains JSON to start from")
    ap.add_argument("--walk", choices=("dev", "dev2", "final"), default=None,
                    help="no search: walk the picks in --out on this suite")
    ap.add_argument("--single", default=None,
                    help="with --walk: the single constant to walk beside the picks")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--address", default=None, help="run the episodes on this Ray cluster")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    from biped_slope_env.benchmark.stratified import cells

    outdir = pathlib.Path(args.out)
    outdir.mkdir(parents=True, exist_ok=True)
    picks_path = outdir / "picks.json"
    picks = json.loads(picks_path.read_text()) if picks_path.exists() else {}

    def load_action(path):
        try:
            return json.loads(pathlib.Path(path).read_text())["action"]
        except (OSError, ValueError, KeyError) as e:
            raise SystemExit(f"error: {path}: not a constant-gains JSON ({e})") from None

    if args.walk:
        if not args.single:
            ap.error("--walk needs --single")
        path = outdir / f"oracle_{args.walk}.json"
        earlier = json.loads(path.read_text()) if path.exists() else None
        result = walk(args.walk, picks, load_action(args.single), args, outdir, earlier)
        atomic_write_text(path, json.dumps(result, indent=1))
        print(f"oracle {result['oracle_success']:.3f}, single {result['single_success']:.3f} "
              f"on {args.walk}; wrote {path}")
        return 0
    todo = args.cells or cells()
    unknown = [c for c in todo if c not in cells()]
    if unknown:
        ap.error(f"unknown cells {', '.join(unknown)}: see stratified.cells()")
    x0 = np.asarray(load_action(args.start) if args.start else np.zeros(6), dtype=float)
    settings = dict(budget=args.budget, episodes=args.episodes, popsize=args.popsize,
                    restarts=args.restarts, sigma=args.sigma, select=args.select,
                    start=args.start, seed=args.seed)
    for cell in todo:
        if cell in picks:
            continue
        t0 = time.time()
        picks[cell] = search_cell(cell, x0, args, outdir) | dict(settings=settings,
                                                                 wall_s=time.time() - t0)
        atomic_write_text(picks_path, json.dumps(picks, indent=1))
        (outdir / f"{_safe(cell)}.cma.pkl").unlink(missing_ok=True)
        print(f"{cell}: picked {picks[cell]['picked']}", file=sys.stderr)
    return 0


if __name__ == "__main__":  # stopped: the picks and each cell's last generation stay
    sys.exit(exit_on_interrupt(main, "cell_oracle", "the same command continues"))
