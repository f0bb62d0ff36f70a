"""Throughput of the env and the harness, measured in one run.

    python benchmarks/bench_env.py [--steps 600] [--repeats 3]

- env steps/s and simulated seconds per wall second with the baseline policy (one process),
  against the full control tick measured in the same run (the env's own overhead);
- SubprocVecEnv throughput with 1 and 2 worker processes;
- evaluate.py episodes per second with --workers 1 and 2 (paper case);
- PPO training fps (train.py with agents/configs/ppo.yml and 2 envs, two rollouts of 1024 x 2
steps).

Every throughput is also printed as a ratio to a bare ``mj_step`` C loop of the same model
measured in the same run (``bench_tick.bare_mj_step``), in ticks of 0.5 ms. Medians of
``--repeats`` runs. Scaling figures need an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import time

import gymnasium as gym
import numpy as np
from bench_tick import bare_mj_step  # benchmarks/, the script's own folder

import biped_slope_env  # noqa: F401
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.simulation import Simulation
from biped_slope_env.terrain import Terrain


def env_rate(n: int) -> tuple[float, float]:
    env = gym.make("BipedSlope-v0", slope_set="paper")
    env.reset(seed=0)
    zero = np.zeros(6, np.float32)
    for _ in range(20):
        env.step(zero)
    t0 = time.perf_counter()
    for _ in range(n):
        _, _, term, trunc, _ = env.step(zero)
        if term or trunc:
            env.reset(seed=0)
    wall = time.perf_counter() - t0
    return n / wall, n * env.unwrapped.decision_period_s / wall  # resets restart the clock


def tick_rate(n_ticks: int) -> float:
    sim = Simulation(DEFAULT_PARAMS, Terrain([(0.22, 7.18)]))
    sim.run(4000)
    t0 = time.perf_counter()
    sim.run(n_ticks)
    return n_ticks / (time.perf_counter() - t0)


def vec_rate(n_envs: int, n: int) -> float:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = make_vec_env("biped_slope_env:BipedSlope-v0", n_envs=n_envs, seed=0,
                        vec_env_cls=SubprocVecEnv)
    venv.reset()
    zero = np.zeros((n_envs, 6), np.float32)
    for _ in range(10):
        venv.step(zero)
    t0 = time.perf_counter()
    for _ in range(n):
        venv.step(zero)
    rate = n * n_envs / (time.perf_counter() - t0)
    venv.close()
    return rate


def evaluate_rate(workers: int, episodes: int) -> float:
    import tempfile

    from agents.evaluation import EvaluateArgs, evaluate

    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        evaluate(EvaluateArgs(slope_set=["paper"], episodes=episodes, workers=workers, out=d,
                              no_plots=True))
        return episodes / (time.perf_counter() - t0)


def ppo_rate(timesteps: int) -> float:
    """PPO training fps (env steps per wall second, updates included) from train.py's summary."""
    import json
    import tempfile

    from agents.training.run import TrainArgs, train

    with tempfile.TemporaryDirectory() as d:
        train(TrainArgs(out=d, timesteps=timesteps, n_envs=2, eval_freq=10 * timesteps,
                        checkpoint_freq=10 * timesteps, progress=False))
        return json.loads((pathlib.Path(d) / "summary.json").read_text())["fps"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=600, help="env steps per measurement")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--episodes", type=int, default=4, help="evaluate.py episodes")
    ap.add_argument("--ppo-steps", type=int, default=4096, help="PPO steps for the fps figure")
    args = ap.parse_args()
    med = statistics.median
    r = args.repeats
    env = [env_rate(args.steps) for _ in range(r)]
    steps_s, sim_s = med(e[0] for e in env), med(e[1] for e in env)
    ticks = med(tick_rate(args.steps * 200) for _ in range(r))
    bare = med(bare_mj_step(20000) for _ in range(r))
    per_step = 200  # ticks per env step (0.1 s decisions)

    def x_bare(steps_per_s: float) -> str:
        return f"{steps_per_s * per_step / bare:.2f}x bare mj_step"

    print(f"bare mj_step (C loop): {bare:,.0f} ticks/s")
    print(f"env: {steps_s:.1f} steps/s = {x_bare(steps_s)}, {sim_s:.2f} simulated s per wall s "
          f"({steps_s * 200:,.0f} ticks/s; full tick alone {ticks:,.0f} ticks/s: the env adds "
          f"{100 * (ticks / (steps_s * 200) - 1):.1f}%)")
    v1 = med(vec_rate(1, args.steps // 2) for _ in range(r))
    v2 = med(vec_rate(2, args.steps // 2) for _ in range(r))
    print(f"SubprocVecEnv: 1 worker {v1:.1f} steps/s ({x_bare(v1)}), 2 workers {v2:.1f} "
          f"steps/s ({x_bare(v2)}; {v2 / v1:.2f}x one worker)")
    e1 = evaluate_rate(1, args.episodes)
    e2 = evaluate_rate(2, args.episodes)
    print(f"evaluate.py (paper case): --workers 1 {e1:.3f} episodes/s, --workers 2 "
          f"{e2:.3f} episodes/s ({e2 / e1:.2f}x)")
    fps = ppo_rate(args.ppo_steps)
    print(f"PPO (train.py, 2 envs, {args.ppo_steps} steps): {fps:.1f} fps ({x_bare(fps)}; "
          f"{fps / v2:.2f}x the 2-worker SubprocVecEnv rate)")


if __name__ == "__main__":
    main()
