"""A learned policy distilled into a schedule over what the controller knows: context or online?

    python -m agents.analysis.distill --policy models/ppo \\
        --load-estimator models/contenders/load_estimator.json --episodes 300 \\
        --out models/contenders/ppo_distilled.json

A learned policy may gain from two things: the context it reads (the gait period T, how loaded
the robot is, the slope) and what it learns within an episode from the steps it has walked
(online tuning). A schedule over the context alone keeps the first and drops the second. So the
policy walks ``--episodes`` fresh ``train``-role draws (as the searches draw theirs, from a
stream of their own); at every decision the context (T, the load estimate of
``--load-estimator``, the slope estimate) and the policy's action are recorded; and the
schedule's table on the grid ``GRID`` is the least-squares fit of the policy's actions by the
schedule's own multilinear interpolation (``fit_table``; a small ridge pulls corners the
policy never visited towards its mean action). Walked like any schedule
(``evaluate.py --policy schedule:PATH``), what it keeps of the policy's success is what context
explains; the rest is online.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

from agents.harness.workers import exit_on_interrupt, map_jobs

INPUTS = ("step_period_s", "load_estimate_kg", "slope_estimate_deg")
GRID = ((1.0, 1.5, 2.0, 2.5, 3.0), (0.0, 2.5, 5.0), (-10.0, 0.0, 10.0))
DRAW_GENERATION = 2_000_000  # the distillation's draws: a stream no search generation uses


def weights(grid, point) -> np.ndarray:
    """The multilinear interpolation weights of ``point`` over the grid's corners (C order),
    clamped to the grid as ``SchedulePolicy.action_at`` clamps."""
    w = np.ones(1)
    for g, v in zip(grid, point, strict=True):
        g = np.asarray(g, dtype=float)
        v = min(max(float(v), g[0]), g[-1])
        i = int(np.clip(np.searchsorted(g, v, side="right") - 1, 0, len(g) - 2))
        u = (v - g[i]) / (g[i + 1] - g[i])
        axis = np.zeros(len(g))
        axis[i], axis[i + 1] = 1.0 - u, u
        w = np.outer(w, axis).ravel()
    return w


def fit_table(contexts, actions, grid=GRID, ridge: float = 1e-3) -> np.ndarray:
    """(corners, 6): the table whose interpolation best fits ``actions`` at ``contexts`` in
    least squares, each corner pulled by ``ridge`` (per sample) towards the mean action."""
    a = np.asarray(actions, dtype=float)
    W = np.array([weights(grid, c) for c in contexts])
    lam = ridge * len(a)
    mean = a.mean(axis=0)
    lhs = W.T @ W + lam * np.eye(W.shape[1])
    rhs = W.T @ a + lam * mean
    return np.clip(np.linalg.solve(lhs, rhs), -1.0, 1.0)


def _walk(args) -> list[tuple[list[float], list[float]]]:
    """(context, action) at each decision of one episode walked by the policy."""
    from agents.policies import load_policy
    from agents.policies.schedule import LoadEstimator, _reader
    from biped_slope_env.benchmark import run_policy_episode

    policy_spec, estimator, spec = args
    policy = load_policy(policy_spec)
    readers = [_reader(n, LoadEstimator(estimator)) for n in INPUTS]
    rows: list = []

    class Recording:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            action, state = policy.predict(obs, state, episode_start, deterministic)
            rows.append(([r(np.asarray(obs)) for r in readers],
                         np.asarray(action, dtype=float).tolist()))
            return action, state

    kwargs = getattr(policy, "env_kwargs", None) or {}
    if not (kwargs.get("controller_obs") and kwargs.get("step_obs")):
        raise ValueError(f"{policy_spec}: distilling needs a policy that observes the "
                         "controller and its last step (controller_obs, step_obs)")
    run_policy_episode(Recording(), spec, env_kwargs=kwargs)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", default="models/ppo")
    ap.add_argument("--load-estimator", required=True, metavar="JSON")
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--ridge", type=float, default=1e-3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--address", default=None, help="run the episodes on this Ray cluster")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    from agents.policies.schedule import write_schedule
    from agents.search.cmaes import generation_draw

    try:
        estimator = json.loads(pathlib.Path(args.load_estimator).read_text())
    except (OSError, ValueError) as e:
        raise SystemExit(f"error: --load-estimator {args.load_estimator}: {e}") from None
    specs = generation_draw(args.seed, DRAW_GENERATION, args.episodes)
    per_episode = map_jobs(_walk, [(args.policy, estimator["weights"], s) for s in specs],
                           args.workers, address=args.address)
    rows = [r for ep in per_episode for r in ep]
    contexts, actions = [c for c, _ in rows], [a for _, a in rows]
    table = fit_table(contexts, actions, GRID, args.ridge)
    fitted = np.array([weights(GRID, c) @ table for c in contexts])
    rms = float(np.sqrt(np.mean((fitted - np.asarray(actions)) ** 2)))
    write_schedule(args.out, list(INPUTS), GRID, table, load_estimator=estimator,
                   distilled_from=args.policy, decisions=len(rows), episodes=len(specs),
                   fit_rms_action=rms, action_std=float(np.std(actions, axis=0).mean()),
                   draws=f"cmaes.generation_draw(seed={args.seed}, {DRAW_GENERATION})",
                   command=" ".join(["python -m agents.analysis.distill", *sys.argv[1:]]))
    print(f"wrote {args.out}: {len(rows)} decisions of {len(specs)} episodes, fit rms "
          f"{rms:.3f} action units (the policy's own spread {np.std(actions, axis=0).mean():.3f})")
    return 0


if __name__ == "__main__":
    sys.exit(exit_on_interrupt(main, "distill", "nothing was written: run it again"))
