"""Black-box search (IPOP-CMA-ES) for the contenders: the best constant and a contextual schedule.

    python -m agents.search --kind constant --budget 4000 --out models/contenders/constant_ipop.json
    python -m agents.search --kind context --start models/contenders/constant_ipop.json \\
        --load-estimator models/contenders/load_estimator.json --budget 4000 \\
        --out models/contenders/context.json

A contender must be searched as hard as the learner it is compared with is trained, on the same
draws:

- **a budget in episodes** (``--budget``), at least the learner's training episodes, recorded in
  the file (``budget_episodes``);
- **fresh draws every generation**: ``--episodes`` new ``train``-role episodes drawn as the
  learners draw theirs (``stratified.draw_episode``, ``CHANGE_MIX``, the second changing-course
  design), and **common random numbers within a generation**: every candidate walks the same
  ones, so candidates differ by their gains, not their luck;
- **restarts with a growing population** (IPOP-CMA-ES: ``--restarts`` more runs of pycma's
  ``CMAEvolutionStrategy``, each from the best point so far with twice the population), the
  budget shared equally between the runs; a run ends early when pycma stops it;
- **fitness by success first**, the mean return (scaled to under one episode's worth) breaking
  ties;
- **selection on val, and val only**: each run's final mean and best candidate of its last
  three generations (and the start point) walk all of ``val``; the best there is written.

Kinds: ``constant``, one residual action; ``context``, a schedule over what the controller knows
at each decision (its gait period T, its load estimate and its slope estimate): a piecewise-
linear function of T (knots at 1, 2 and 3 s) plus a linear term in each of the load and the
slope, laid on the schedule's grid (T x load 0, 5 kg x slope -10, +10 deg), exact inside it;
``context2``, the same with knots at 1, 1.3, 1.6, 2.3 and 3 s, so that the fast gaits have
knots of their own (``KNOTS``). The constant is a schedule with every knot at it and its linear
terms at zero, which is where the search starts. The file records the budget, the generations,
the final step size and the final mean's ``val`` score beside the pick's.
Every generation is appended to ``<out>.progress.json``; the optimiser's state to ``<out>.cma.pkl``,
from which ``--resume`` continues. ``--address`` runs the episodes as Ray tasks on a cluster.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import pickle
import sys
import time

import numpy as np

from agents.harness.workers import exit_on_interrupt, map_jobs
from biped_slope_env.fileio import atomic_path, atomic_write_text

RETURN_SCALE = 1e-5  # return's weight in the fitness: ties in success only
DRAW_BASE = 40_000  # the train-role streams of these searches: [DRAW_BASE, seed, generation]
T_KNOTS_S = (1.0, 2.0, 3.0)
# each schedule kind's knots in T [s]: context2 gives the fast end knots of its own
KNOTS = {"context": T_KNOTS_S, "context2": (1.0, 1.3, 1.6, 2.3, 3.0)}
LOAD_KNOTS_KG = (0.0, 5.0)
SLOPE_KNOTS_DEG = (-10.0, 10.0)
CONTEXT_INPUTS = ("step_period_s", "load_estimate_kg", "slope_estimate_deg")


def dims(kind: str) -> int:
    return 6 if kind == "constant" else 6 * (len(KNOTS[kind]) + 2)


def bounds(kind: str) -> tuple[list[float], list[float]]:
    """The search box: actions within [-1, 1]; a context schedule's linear terms within ±2 (the
    change of the action across the whole load or slope axis)."""
    if kind == "constant":
        return [-1.0] * 6, [1.0] * 6
    n_level = 6 * len(KNOTS[kind])
    return [-1.0] * n_level + [-2.0] * 12, [1.0] * n_level + [2.0] * 12


def context_table(x, kind: str = "context") -> np.ndarray:
    """The schedule's actions on its grid (T x load x slope, C order) from the search vector:
    the T knots' actions, then the load's and the slope's linear terms."""
    x = np.asarray(x, dtype=float)
    n = len(KNOTS[kind])
    level = x[:6 * n].reshape(n, 6)
    d_load, d_slope = x[6 * n:6 * n + 6], x[6 * n + 6:6 * n + 12]
    table = np.empty((n, 2, 2, 6))
    for i in range(n):
        for j, lj in enumerate((-0.5, 0.5)):
            for k, sk in enumerate((-0.5, 0.5)):
                table[i, j, k] = level[i] + lj * d_load + sk * d_slope
    return np.clip(table, -1.0, 1.0)


def start_vector(kind: str, action) -> np.ndarray:
    a = np.asarray(action, dtype=float)
    if kind == "constant":
        return a.copy()
    return np.concatenate([np.tile(a, len(KNOTS[kind])), np.zeros(12)])


def vector_on_knots(schedule: dict, kind: str) -> np.ndarray:
    """A schedule file's search vector moved onto ``kind``'s knots: the T levels interpolated
    (linearly, as the schedule does), the load and slope terms kept."""
    x = np.asarray(schedule["search_vector"], dtype=float)
    theirs = schedule["grid"][0]
    levels = x[:6 * len(theirs)].reshape(len(theirs), 6)
    mine = np.array([[np.interp(t, theirs, levels[:, j]) for j in range(6)]
                     for t in KNOTS[kind]])
    return np.concatenate([mine.ravel(), x[6 * len(theirs):]])


def make_policy(kind: str, x, estimator=None):
    from agents.policies import ConstantPolicy, SchedulePolicy

    if kind == "constant":
        return ConstantPolicy(np.clip(np.asarray(x, dtype=float), -1.0, 1.0))
    return SchedulePolicy(list(CONTEXT_INPUTS), [KNOTS[kind], LOAD_KNOTS_KG, SLOPE_KNOTS_DEG],
                          context_table(x, kind).reshape(-1, 6), load_estimator=estimator)


def _episode(args) -> tuple[bool, float]:
    from biped_slope_env.benchmark import run_policy_episode

    kind, x, estimator, spec = args
    policy = make_policy(kind, x, estimator)
    r = run_policy_episode(policy, spec, env_kwargs=getattr(policy, "env_kwargs", None))
    return bool(r["success"]), float(r["return"])


def score(kind: str, cands, estimator, specs, workers: int, address: str | None) -> np.ndarray:
    """(candidates, 2): success rate and mean return of each candidate on ``specs``."""
    jobs = [(kind, np.asarray(c).tolist(), estimator, s) for c in cands for s in specs]
    res = np.array(map_jobs(_episode, jobs, workers, address=address), dtype=float)
    return res.reshape(len(cands), len(specs), 2).mean(axis=1)


def key(sr) -> float:
    return float(sr[0] + RETURN_SCALE * sr[1])


def generation_draw(seed: int, generation: int, n: int, cell: str | None = None) -> list:
    """The fresh train-role episodes of one generation: drawn as the learners draw theirs, or,
    for ``cell``, that cell's episodes (the changing courses of the second design), from a
    stream of the cell's own."""
    from biped_slope_env.benchmark.stratified import CHANGE_MIX, cells, draw_cell, draw_episode

    if cell is None:
        rng = np.random.default_rng([DRAW_BASE, seed, generation])
        return [draw_episode(rng, *CHANGE_MIX, design=2) for _ in range(n)]
    rng = np.random.default_rng([DRAW_BASE, seed, generation, 1 + cells().index(cell)])
    return [draw_cell(cell, rng, design=2) for _ in range(n)]


class Search:
    """The IPOP state: the runs so far, the current optimiser, the history and the budget."""

    def __init__(self, kind: str, x0, sigma: float, popsize: int, budget: int, restarts: int,
                 seed: int, cell: str | None = None) -> None:
        self.kind, self.sigma, self.budget, self.restarts, self.seed = (kind, sigma, budget,
                                                                        restarts, seed)
        self.cell = cell  # draw only this cell's episodes (the per-cell oracle)
        self.x0 = np.asarray(x0, dtype=float)
        self.popsize0 = popsize or 4 + int(3 * np.log(dims(kind)))
        self.run, self.used, self.generation, self.history = 0, 0, 0, []
        self.best = (-np.inf, self.x0.tolist())  # (key, x) over every generation
        self.finalists: list[dict] = []
        self.es = self._new_run()

    def _new_run(self):
        import cma

        lo, hi = bounds(self.kind)
        start = self.x0 if self.run == 0 else np.asarray(self.best[1])
        opts = {"bounds": [lo, hi], "popsize": self.popsize0 * 2 ** self.run,
                "seed": self.seed * 100 + self.run + 1, "verbose": -9}
        self.run_used = 0
        return cma.CMAEvolutionStrategy(start, self.sigma, opts)

    def share(self) -> float:
        return self.budget / (self.restarts + 1)

    def done(self) -> bool:
        return self.used >= self.budget

    def step(self, n_episodes: int, estimator, workers: int, address: str | None) -> dict:
        cands = self.es.ask()
        if self.generation == 0:
            cands[0] = self.x0.copy()  # the starting point is always scored
        specs = generation_draw(self.seed, self.generation, n_episodes,
                                getattr(self, "cell", None))
        sr = score(self.kind, cands, estimator, specs, workers, address)
        self.es.tell(cands, [-key(r) for r in sr])
        walked = len(cands) * len(specs)
        self.used += walked
        self.run_used += walked
        i = int(np.argmax([key(r) for r in sr]))
        entry = dict(generation=self.generation, run=self.run, popsize=len(cands),
                     episodes=len(specs), best_success=float(sr[i, 0]),
                     best_return=float(sr[i, 1]), mean_success=float(sr[:, 0].mean()),
                     best_x=np.asarray(cands[i]).tolist(),
                     mean_x=np.asarray(self.es.mean).tolist(), used_episodes=self.used)
        self.history.append(entry)
        if key(sr[i]) > self.best[0]:
            self.best = (key(sr[i]), np.asarray(cands[i]).tolist())
        self.generation += 1
        if (self.es.stop() or self.run_used >= self.share()) and not self.done():
            self._close_run()
            self.run += 1
            self.es = self._new_run()
        elif self.done():
            self._close_run()
        return entry

    def _close_run(self) -> None:
        mine = [h for h in self.history if h["run"] == self.run]
        last = max(mine[-3:], key=lambda h: h["best_success"] + RETURN_SCALE * h["best_return"])
        self.finalists += [dict(run=self.run, what="final mean",
                                x=np.asarray(self.es.result.xfavorite).tolist()),
                           dict(run=self.run, what=f"best of generation {last['generation']}",
                                x=last["best_x"])]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--kind", choices=("constant", *KNOTS), required=True,
                    help="constant, or a schedule over T (knots: context 1, 2, 3 s; context2 "
                         "1, 1.3, 1.6, 2.3, 3 s), the load and the slope estimate")
    ap.add_argument("--out", required=True, help="the JSON file to write")
    ap.add_argument("--budget", type=int, default=4000,
                    help="train-role episodes the search walks in all (default: %(default)s)")
    ap.add_argument("--episodes", type=int, default=20,
                    help="fresh episodes per generation, walked by every candidate "
                         "(default: %(default)s)")
    ap.add_argument("--restarts", type=int, default=2,
                    help="IPOP restarts after the first run (default: %(default)s)")
    ap.add_argument("--popsize", type=int, default=0,
                    help="the first run's population (default: pycma's, 4 + 3 ln n)")
    ap.add_argument("--sigma", type=float, default=0.3, help="initial step (action units)")
    ap.add_argument("--start", default=None,
                    help="a constant-gains JSON to start from (default: the hand-tuned gains)")
    ap.add_argument("--start-schedule", default=None, metavar="JSON",
                    help="a schedule kind's search from another schedule's search vector (a "
                         "context or context2 file): its T knots interpolated onto this "
                         "kind's, its load and slope terms as they are")
    ap.add_argument("--load-estimator", default=None, metavar="JSON",
                    help="context: the load estimate's calibration "
                         "(python -m agents.search.load_estimator)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--address", default=None, help="run the episodes on this Ray cluster")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--resume", action="store_true", help="continue from <out>.cma.pkl")
    args = ap.parse_args(argv)
    from tqdm import tqdm

    from biped_slope_env.benchmark.stratified import stratified_suite

    estimator = None
    if args.kind in KNOTS:
        if not args.load_estimator:
            ap.error(f"--kind {args.kind} needs --load-estimator")
        estimator = json.loads(pathlib.Path(args.load_estimator).read_text())["weights"]
    out = pathlib.Path(args.out)
    progress_path, state_path = out.with_suffix(".progress.json"), out.with_suffix(".cma.pkl")
    x0 = np.zeros(6)
    if args.start:
        x0 = np.asarray(json.loads(pathlib.Path(args.start).read_text())["action"], float)
    start = start_vector(args.kind, x0)
    if args.start_schedule:
        if args.kind not in KNOTS:
            ap.error("--start-schedule starts a schedule kind")
        start = vector_on_knots(json.loads(pathlib.Path(args.start_schedule).read_text()),
                                args.kind)
    if args.resume and state_path.exists():
        with open(state_path, "rb") as f:
            search = pickle.load(f)
        print(f"resuming at generation {search.generation}, {search.used} episodes walked",
              file=sys.stderr)
    else:
        search = Search(args.kind, start, args.sigma, args.popsize,
                        args.budget, args.restarts, args.seed)
    t0 = time.time()
    print(f"{args.kind}: {dims(args.kind)} numbers, {args.episodes} fresh episodes per "
          f"generation, budget {args.budget} episodes, {args.restarts} restarts",
          file=sys.stderr)
    with tqdm(total=args.budget, initial=search.used, desc="episodes", disable=None) as bar:
        while not search.done():
            before = search.used
            h = search.step(args.episodes, estimator, args.workers, args.address)
            bar.update(search.used - before)
            tqdm.write(f"gen {h['generation']} (run {h['run']}, popsize {h['popsize']}): best "
                       f"{h['best_success']:.3f}, mean {h['mean_success']:.3f}, "
                       f"{search.used} episodes")
            with atomic_path(state_path, suffix=".pkl") as tmp, open(tmp, "wb") as f:
                pickle.dump(search, f)
            atomic_write_text(progress_path, json.dumps(search.history, indent=1))
    finalists = [dict(run=-1, what="the start", x=search.x0.tolist()), *search.finalists]
    val = stratified_suite("val")
    vs = score(args.kind, [f["x"] for f in finalists], estimator, val, args.workers,
               args.address)
    for f, r in zip(finalists, vs, strict=True):
        f.update(val_success=float(r[0]), val_return=float(r[1]))
    pick = int(np.argmax([key(r) for r in vs]))
    x = np.asarray(finalists[pick]["x"])
    meta = dict(method="IPOP-CMA-ES (pycma), fresh train-role draws per generation, common "
                       "random numbers within one, fitness success then return; selected on "
                       "val", budget_episodes=search.used, fresh_draws=True,
                restarts=search.run, runs=search.run + 1,
                popsizes=sorted({h["popsize"] for h in search.history}),
                generations=search.generation, episodes_per_generation=args.episodes,
                draws=f"stratified.draw_episode, CHANGE_MIX, design 2, streams "
                      f"[{DRAW_BASE}, {args.seed}, generation]",
                val_episodes=len(val) * len(finalists), val_success=float(vs[pick, 0]),
                val_return=float(vs[pick, 1]), picked=finalists[pick]["what"],
                picked_run=finalists[pick]["run"],
                finalists=[{k: v for k, v in f.items() if k != "x"} for f in finalists],
                final_step_size=float(search.es.sigma),
                final_mean_val_success=next(
                    (f["val_success"] for f in reversed(finalists) if f["what"] == "final mean"),
                    None),
                wall_s=time.time() - t0,
                command=" ".join(["python -m agents.search", *sys.argv[1:]]))
    if args.kind == "constant":
        atomic_write_text(out, json.dumps({"action": np.clip(x, -1, 1).tolist(), **meta},
                                          indent=2))
    else:
        from agents.policies.schedule import write_schedule

        write_schedule(out, list(CONTEXT_INPUTS),
                       [KNOTS[args.kind], LOAD_KNOTS_KG, SLOPE_KNOTS_DEG],
                       context_table(x, args.kind).reshape(-1, 6), search_vector=x.tolist(),
                       load_estimator=json.loads(pathlib.Path(args.load_estimator).read_text()),
                       **meta)
    print(f"wrote {out}: val success {vs[pick, 0]:.3f} ({finalists[pick]['what']}, run "
          f"{finalists[pick]['run']}), {search.used} train episodes")
    return 0


KEPT = "every finished generation is in <out>.progress.json and <out>.cma.pkl: --resume continues"

if __name__ == "__main__":
    sys.exit(exit_on_interrupt(main, "agents.search", KEPT))
