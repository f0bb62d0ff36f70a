"""Best constant gains: a black-box search (CMA-ES) over the training distribution.

The honest contender for a learned policy: one fixed residual action for the whole episode.

    python -m agents.constant --out models/constant.json --generations 8 --episodes 6

Fitness is the mean return over ``--episodes`` training episodes with common random numbers
(the same seeds for every candidate in a generation, new seeds each generation).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

import numpy as np

from biped_slope_env.fileio import atomic_write_text
from biped_slope_env.workers import process_pool


class ConstantPolicy:
    """A fixed residual action, loaded from a small JSON file."""

    def __init__(self, action, name: str = "constant") -> None:
        a = np.asarray(action, dtype=np.float32)
        if a.shape != (6,) or not np.all(np.isfinite(a)):
            raise ValueError(f"a constant policy needs 6 finite numbers, got {action!r}")
        self.action = np.clip(a, -1, 1)
        self.name = name

    @classmethod
    def load(cls, path: str | os.PathLike) -> ConstantPolicy:
        path = pathlib.Path(path)
        try:
            data = json.loads(path.read_text())
            return cls(data["action"], name=f"constant:{path.name}")
        except FileNotFoundError:
            raise FileNotFoundError(f"{path}: no such constant-gains file") from None
        except (json.JSONDecodeError, KeyError, TypeError) as e:
            raise ValueError(f"{path}: not a constant-gains file ({e}); expected "
                             '{"action": [6 numbers], ...}') from None

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        if obs.ndim == 2:
            return np.repeat(self.action[None], obs.shape[0], axis=0), state
        return self.action.copy(), state


def _episode_return(args) -> float:
    action, seed, env_kwargs = args
    import gymnasium as gym

    import biped_slope_env  # noqa: F401

    env = gym.make("BipedSlope-v0", **env_kwargs)
    env.reset(seed=int(seed))
    total = 0.0
    a = np.asarray(action, np.float32)
    while True:
        _, r, term, trunc, _ = env.step(a)
        total += r
        if term or trunc:
            return total


def main(argv=None) -> int:
    from agents.ppo import load_config

    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="models/constant.json", help="where to write the gains")
    ap.add_argument("--config", default="agents/ppo.yml",
                    help="its env_kwargs define the training distribution")
    ap.add_argument("--generations", type=int, default=8)
    ap.add_argument("--popsize", type=int, default=8)
    ap.add_argument("--episodes", type=int, default=6, help="episodes per fitness evaluation")
    ap.add_argument("--sigma", type=float, default=0.4, help="initial step size (action units)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    import cma
    from tqdm import tqdm

    env_kwargs = load_config(args.config)["env_kwargs"]
    opts = {"bounds": [-1, 1], "popsize": args.popsize, "seed": args.seed + 1, "verbose": -9}
    es = cma.CMAEvolutionStrategy(np.zeros(6), args.sigma, opts)
    rng = np.random.default_rng(args.seed)
    history = []
    t0 = time.time()
    with process_pool(args.workers) as ex:
        for gen in tqdm(range(args.generations), desc="CMA-ES generations"):
            seeds = rng.integers(0, 2**31, args.episodes)
            cands = es.ask()
            if gen == 0:
                cands[0] = np.zeros(6)  # the baseline is always in the first generation
            jobs = [(c, s, env_kwargs) for c in cands for s in seeds]
            rets = np.array(list(ex.map(_episode_return, jobs))).reshape(len(cands), -1)
            fitness = -rets.mean(axis=1)
            es.tell(cands, fitness.tolist())
            best = int(np.argmin(fitness))
            history.append(dict(generation=gen, best_return=float(-fitness[best]),
                                mean_return=float(-fitness.mean()),
                                best_action=np.asarray(cands[best]).tolist(),
                                baseline_return=float(rets[0].mean()) if gen == 0 else None))
            tqdm.write(f"gen {gen}: best {-fitness[best]:.1f}, mean {-fitness.mean():.1f}, "
                       f"action {np.round(cands[best], 2).tolist()}")
    xbest = np.asarray(es.result.xfavorite if es.result.xfavorite is not None else es.result.xbest)
    out = dict(action=np.clip(xbest, -1, 1).tolist(), method="CMA-ES (pycma)",
               generations=args.generations, popsize=args.popsize, episodes=args.episodes,
               seed=args.seed, env_kwargs=env_kwargs, wall_s=time.time() - t0, history=history,
               command=" ".join(["python -m agents.constant", *sys.argv[1:]]))
    atomic_write_text(args.out, json.dumps(out, indent=2))
    print(f"wrote {args.out}: action {np.round(out['action'], 3).tolist()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
