"""Calibrate the load estimate a schedule reads: the payload from the DOB's estimates.

    python -m agents.search.load_estimator --episodes 400 --workers 2 \\
        --out models/contenders/load_estimator.json

Walks fresh ``train``-role draws (the learners' mixture of cells, changing courses among them)
with a policy (default: the best constant), and at every landing records what the controller
knows (``LoadEstimator.FEATURES``: the DOB's estimates averaged over the step just walked, the
gait period, the slope estimate) beside the payload the plant carried during that step (ground
truth, used here only: the estimate never sees it when it runs). The weights are the least
squares fit on the first half of the episodes; the file reports the estimate's error on the
second half.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from agents.harness.workers import exit_on_interrupt, map_jobs
from biped_slope_env.fileio import atomic_write_text

GENERATION = 30_000  # the train-role generations these draws take (apart from the searches')


def _walk(args) -> list[tuple[list[float], float]]:
    """(features, payload during the step) at each landing of one episode."""
    import gymnasium as gym

    import biped_slope_env  # noqa: F401
    from agents.policies import load_policy
    from agents.policies.schedule import LoadEstimator

    spec, policy_spec = args
    policy = load_policy(policy_spec)
    cond = {k: v for k, v in spec.conditions.items()}
    env = gym.make("BipedSlope-v0", controller_obs=True, step_obs=True, decision="step", **cond)
    obs, _ = env.reset(seed=spec.seed, options={"terrain": spec.terrain})
    plant = env.unwrapped.sim.plant
    rows, carried = [], plant.payload_kg
    while True:
        action, _ = policy.predict(obs)
        obs, _, term, trunc, _ = env.step(action)
        if term or trunc:
            break
        rows.append((LoadEstimator.features(obs).tolist(), carried))
        carried = plant.payload_kg  # a load picked up at this landing rides the next step
    env.close()
    return rows


def draws(episodes: int, seed: int) -> list:
    from biped_slope_env.benchmark.stratified import CHANGE_MIX, draw_episode

    rng = np.random.default_rng([GENERATION, seed])
    return [draw_episode(rng, *CHANGE_MIX, design=2) for _ in range(episodes)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=400)
    ap.add_argument("--policy", default="constant:models/contenders/constant_strat.json")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    from agents.policies.schedule import LoadEstimator

    specs = draws(args.episodes, args.seed)
    per_episode = map_jobs(_walk, [(s, args.policy) for s in specs], args.workers)
    half = len(per_episode) // 2
    fit = [r for ep in per_episode[:half] for r in ep]
    test = [r for ep in per_episode[half:] for r in ep]
    X, y = np.array([f for f, _ in fit]), np.array([p for _, p in fit])
    w, *_ = np.linalg.lstsq(X, y, rcond=None)
    Xt, yt = np.array([f for f, _ in test]), np.array([p for _, p in test])
    err = Xt @ w - yt
    bands = {f"{lo:g}-{hi:g} kg": float(np.mean(Xt[(yt >= lo) & (yt < hi)] @ w))
             for lo, hi in ((0, 1.0), (1.0, 2.5), (2.5, 5.0), (5.0, 11.0))
             if np.any((yt >= lo) & (yt < hi))}
    out = {"weights": w.tolist(), "features": list(LoadEstimator.FEATURES),
           "fit_steps": len(fit), "test_steps": len(test),
           "test_rms_kg": float(np.sqrt(np.mean(err ** 2))),
           "test_mean_estimate_by_true_load": bands,
           "policy": args.policy, "episodes": args.episodes, "generation": GENERATION,
           "seed": args.seed,
           "command": " ".join(["python -m agents.search.load_estimator", *sys.argv[1:]])}
    atomic_write_text(args.out, json.dumps(out, indent=1) + "\n")
    print(f"{len(fit)} steps fit, {len(test)} tested: rms {out['test_rms_kg']:.2f} kg; "
          f"mean estimate by true load {bands}; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(exit_on_interrupt(main, "load_estimator", "nothing was written: run it again"))
