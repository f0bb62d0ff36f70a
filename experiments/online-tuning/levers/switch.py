"""The headroom of knowing when the load arrives or the ground turns slippery: a privileged
two-constant diagnostic.

Goal 4 of the online-tuning study asks a learned policy to beat the per-condition oracle constant on the
change courses (``benchmark/stratified.py``: a load of 2.5-5 kg picked up at a random step
while the ground goes up, flat, down and over a ridge). The oracle's pick there is
``models/constant_strat.json``. Before asking PPO for it, this measures whether a *second*
constant after the pickup is worth anything when the pickup is known exactly:

- ``EventSwitchPolicy`` holds one residual action until the episode's true pickup step
  (``payload_add_step``, read from the episode's spec: ground truth, so this is a diagnostic,
  never a contender, and ``evaluate.py`` cannot load it), then another. With the same action
  on both sides it is the constant, bit for bit (tested). ``--cell patch`` asks the same of
  the friction-patch courses: the second action while on the patch (``switch_window``).
- ``python -m agents.switch`` searches the action after the pickup with CMA-ES (pycma, as
  ``agents/search.py`` does: common random numbers on a train-role draw, fitness success then
  return), the action before it fixed, and then walks the finalists and the constant on a
  fresh train-role draw, paired within episodes (``benchmark.stats.paired_bootstrap_ci``).

    python -m agents.switch --before models/constant_strat.json --generation 910 \\
        --change 48 --judge-generation 911 --judge-change 96 --out results/switch/load.json

``--resume`` continues an interrupted search from ``<out>.cma.pkl``. Only ``train``-role
draws are walked: nothing here touches ``val``, ``val_changing`` or ``heldout``.

Measured (2026-12-18, 39 min on 2 workers; ``docs/data/switch_load.json``): the search took
the after-pickup constant from 31 to 37 of its 48 courses, and on the 96 fresh ones it walked
56 against the single constant's 63 (−0.073 [−0.167, +0.021]). Knowing the pickup exactly
bought nothing a search on 48 courses could find; its +6 of 48 was selection. On the patch
(``--cell patch``, 38 min, ``docs/data/switch_patch.json``): 35 to 41 of 48 where it searched,
76 against 80 of 96 fresh (−0.042 [−0.104, +0.010]).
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
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.workers import process_pool

__all__ = ["EventSwitchPolicy", "switch_window", "main"]

STEP_ADVANCE_M = DEFAULT_PARAMS.gait.D_m / 2  # the hip's advance per step (Eq. 2: D/2, 0.1 m)


class EventSwitchPolicy:
    """``after`` while ``start_step <= steps landed < end_step``, ``before`` otherwise
    (privileged: the window comes from the episode's spec, ``switch_window``; ``start_step``
    0 never switches)."""

    env_kwargs = {"controller_obs": True, "step_obs": True}

    def __init__(self, before, after, start_step: int, course_steps: int,
                 end_step: int | None = None) -> None:
        self.before = np.clip(np.asarray(before, np.float32), -1.0, 1.0)
        self.after = np.clip(np.asarray(after, np.float32), -1.0, 1.0)
        if self.before.shape != (6,) or self.after.shape != (6,):
            raise ValueError("before and after must be 6 residual actions each")
        self.start_step = int(start_step)
        self.end_step = course_steps + 1 if end_step is None else int(end_step)
        self.course_steps = int(course_steps)
        self.name = "event_switch"

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        from biped_slope_env.env import observation_field

        landed = round(float(observation_field(np.asarray(observation),
                                                "course_progress")[0]) * self.course_steps)
        switched = 1 <= self.start_step <= landed < self.end_step
        return (self.after if switched else self.before).copy(), state


def switch_window(spec) -> tuple[int, int | None]:
    """(first, last + 1) landing count of the second constant for one episode (ground truth).
    A change course: from the pickup on. A friction-patch course: the steps on the patch,
    approximately, the hip advancing ``STEP_ADVANCE_M`` per landing: landings n with
    ``n * STEP_ADVANCE_M`` in [patch start - one step, patch end]. The feet run ahead of that
    by up to 0.2 m late in a course (four train-role patch courses traced), so the window
    starts at the first step on the patch and ends up to two steps after the last."""
    c = spec.conditions
    if c.get("patch_friction", 0.0) > 0:
        a = STEP_ADVANCE_M
        start = int(np.ceil((c["patch_start_m"] - a) / a))
        end = int(np.floor((c["patch_start_m"] + c["patch_length_m"]) / a)) + 1
        return max(start, 1), end
    return int(round(c.get("payload_add_step", 0))), None


def _episode(args) -> tuple[bool, float]:
    from biped_slope_env.benchmark import run_policy_episode

    before, after, spec = args
    start, end = switch_window(spec)
    policy = EventSwitchPolicy(before, after, start, int(spec.conditions["course_steps"]), end)
    r = run_policy_episode(policy, spec, env_kwargs=policy.env_kwargs)
    return bool(r["success"]), float(r["return"])


def walk(pool, before, afters, specs) -> np.ndarray:
    """(candidates, episodes, 2): success and return of each ``after`` on each episode."""
    jobs = [(list(before), list(map(float, a)), s) for a in afters for s in specs]
    out = np.array(list(pool.map(_episode, jobs)), dtype=float)
    return out.reshape(len(afters), len(specs), 2)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--before", required=True, help="constant-gains JSON held until the pickup")
    ap.add_argument("--out", required=True, help="the JSON file to write")
    ap.add_argument("--cell", choices=("change", "patch"), default="change",
                    help="change: switch at the load pickup; patch: while on the slippery "
                         "patch (default: %(default)s)")
    ap.add_argument("--generation", type=int, default=910, help="train-role draw searched on")
    ap.add_argument("--change", type=int, default=48, help="courses of --cell searched on")
    ap.add_argument("--judge-generation", type=int, default=911,
                    help="fresh train-role draw the finalists are judged on")
    ap.add_argument("--judge-change", type=int, default=96, help="courses judged on")
    ap.add_argument("--generations", type=int, default=5)
    ap.add_argument("--popsize", type=int, default=8)
    ap.add_argument("--sigma", type=float, default=0.3, help="initial step (action units)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--resume", action="store_true", help="continue from <out>.cma.pkl")
    args = ap.parse_args(argv)
    if args.generation == args.judge_generation:
        ap.error("--judge-generation must differ from --generation (a fresh draw)")
    import cma
    from tqdm import tqdm

    from agents.search import _key
    from biped_slope_env.benchmark.stats import paired_bootstrap_ci
    from biped_slope_env.benchmark.stratified import stratified_suite

    try:
        before = np.asarray(json.loads(pathlib.Path(args.before).read_text())["action"], float)
    except (OSError, ValueError, KeyError) as e:
        ap.error(f"--before {args.before}: not a constant-gains file ({e})")
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    state_path = out.with_suffix(".cma.pkl")

    def draw(n, generation):
        change, patch = (n, 0) if args.cell == "change" else (0, n)
        return stratified_suite("train", 0, change, generation=generation, patch=patch)

    search_set = draw(args.change, args.generation)
    judge_set = draw(args.judge_change, args.judge_generation)
    config = dict(cell=args.cell, before=before.tolist(), generation=args.generation,
                  courses=args.change, popsize=args.popsize, sigma=args.sigma, seed=args.seed)
    if args.resume and state_path.exists():
        with open(state_path, "rb") as f:
            es, history, saved = pickle.load(f)
        if saved != config:
            ap.error(f"--resume: {state_path} is a search of {saved}, not of {config}")
    else:
        es = cma.CMAEvolutionStrategy(before, args.sigma,
                                      {"bounds": [-1, 1], "popsize": args.popsize,
                                       "seed": args.seed + 1, "verbose": -9})
        history = []
    t0 = time.time()
    with process_pool(args.workers) as pool:
        for gen in tqdm(range(len(history), args.generations), desc="CMA-ES generations"):
            cands = es.ask()
            if gen == 0:
                cands[0] = before.copy()  # no switch at all is always scored
            sr = walk(pool, before, cands, search_set).mean(axis=1)
            keys = [_key(r) for r in sr]
            es.tell(cands, [-k for k in keys])
            b = int(np.argmax(keys))
            history.append(dict(generation=gen, best_success=float(sr[b, 0]),
                                mean_success=float(sr[:, 0].mean()),
                                best_x=np.asarray(cands[b]).tolist(), wall_s=time.time() - t0))
            tqdm.write(f"gen {gen}: best {sr[b, 0]:.3f} of {len(search_set)}, "
                       f"mean {sr[:, 0].mean():.3f}"
                       + (f" (no switch {sr[0, 0]:.3f})" if gen == 0 else ""))
            with atomic_path(state_path, suffix=".pkl") as tmp, open(tmp, "wb") as f:
                pickle.dump((es, history, config), f)
        finalists = [h["best_x"] for h in history[-2:]] + [es.result.xfavorite.tolist()]
        fs = walk(pool, before, finalists, search_set).mean(axis=1)  # chosen here, not below
        pick = int(np.argmax([_key(r) for r in fs]))
        judged = walk(pool, before, [before, finalists[pick]], judge_set)
    mean, low, high = paired_bootstrap_ci(judged[1, :, 0], judged[0, :, 0])
    diff = dict(mean=mean, low=low, high=high)
    result = dict(cell=args.cell, before=before.tolist(),
                  after=np.clip(finalists[pick], -1, 1).tolist(),
                  search=dict(generation=args.generation, episodes=len(search_set),
                              finalists_success=fs[:, 0].tolist(), picked=pick,
                              history=history),
                  judge=dict(generation=args.judge_generation, episodes=len(judge_set),
                             constant_walked=int(judged[0, :, 0].sum()),
                             switch_walked=int(judged[1, :, 0].sum()),
                             difference=diff,
                             constant_success=judged[0, :, 0].astype(bool).tolist(),
                             switch_success=judged[1, :, 0].astype(bool).tolist(),
                             seeds=[s.seed for s in judge_set]),
                  wall_s=time.time() - t0,
                  command=" ".join(["python -m agents.switch", *sys.argv[1:]]))
    atomic_write_text(out, json.dumps(result, indent=2) + "\n")
    print(f"wrote {out}: on {len(judge_set)} fresh {args.cell} courses the switch walked "
          f"{result['judge']['switch_walked']}, the constant {result['judge']['constant_walked']}"
          f" ({diff['mean']:+.3f} [{diff['low']:+.3f}, {diff['high']:+.3f}])")
    return 0


if __name__ == "__main__":
    sys.exit(main())
