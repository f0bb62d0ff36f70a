"""The env's default path against the physics alone, on the same walking states, in one run.

    python benchmarks/bench_pace.py [--decisions 150] [--repeats 9]

A walk of the paper's slope with the hand-tuned gains (``env.step`` with the zero action at the
default 0.1 s decision) is recorded as MuJoCo states, one at the start of each decision. Then,
alternating, medians of ``--repeats`` rounds:

- ``bare mj_step``: from each recorded state, MuJoCo's own C loop (``mj_step(m, d, n)``) runs
  the decision's ticks with the state's torques held: the physics alone, no controller, no
  Python between ticks;
- ``compiled loop alone``: ``Simulation.run`` over the same decisions (controller and physics
  in C, fall checks every 20 ticks), none of the env's per-decision work;
- ``env.step``: the same decisions walked by a copy of the env (``copy.deepcopy``) from the
  walk's first state: controller, physics, fall checks, observation, reward and info.

It reports ``env.step``'s ticks/s as a fraction of the bare ``mj_step``'s (the physics' pace).
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time

import gymnasium as gym
import mujoco
import numpy as np

import biped_slope_env  # noqa: F401  (registers BipedSlope-v0)


def recorded_walk(decisions: int):
    """(an env at the walk's start, the MuJoCo state at each decision's start)."""
    env = gym.make("BipedSlope-v0").unwrapped
    env.reset(seed=0, options={"terrain": [(0.22, 7.18)]})
    zero = np.zeros(6, np.float32)
    for _ in range(10):  # past the settle, into the walk
        env.step(zero)
    start = copy.deepcopy(env)
    m, d = env.sim.plant.model, env.sim.plant.data
    states = []
    for _ in range(decisions):
        snap = mujoco.MjData(m)
        mujoco.mj_copyData(snap, m, d)
        states.append(snap)
        _, _, term, trunc, _ = env.step(zero)
        if term or trunc:
            raise SystemExit(f"the walk ended after {len(states)} decisions: pass fewer")
    return start, states


def env_rate(start, n: int) -> float:
    env = copy.deepcopy(start)
    zero = np.zeros(6, np.float32)
    t0 = time.perf_counter()
    for _ in range(n):
        env.step(zero)
    return n * env.n_ticks / (time.perf_counter() - t0)


def loop_rate(start, n: int) -> float:
    env = copy.deepcopy(start)
    sim = env.sim
    t0 = time.perf_counter()
    for _ in range(n):
        sim.run(env.n_ticks)
    return n * env.n_ticks / (time.perf_counter() - t0)


def bare_rate(start, states) -> float:
    m = start.sim.plant.model
    d = mujoco.MjData(m)
    n_ticks, total = start.n_ticks, 0.0
    for snap in states:
        mujoco.mj_copyData(d, m, snap)
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, n_ticks)
        total += time.perf_counter() - t0
    return len(states) * n_ticks / total


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--decisions", type=int, default=150,
                    help="decisions of 0.1 s walked (default: %(default)s, 15 s of walking)")
    ap.add_argument("--repeats", type=int, default=9,
                    help="rounds, alternating (the medians are reported; default: %(default)s)")
    args = ap.parse_args()
    start, states = recorded_walk(args.decisions)
    env_rate(start, 5)  # warm
    bare, loop, env = [], [], []
    for _ in range(args.repeats):
        bare.append(bare_rate(start, states))
        loop.append(loop_rate(start, args.decisions))
        env.append(env_rate(start, args.decisions))
    b, lp, e = (statistics.median(v) for v in (bare, loop, env))
    print(f"{'measurement':<40}{'ticks/s':>10}{'us/tick':>9}{'x bare':>8}")
    for name, rate in (("bare mj_step, same states", b),
                       ("compiled loop alone (Simulation.run)", lp),
                       ("env.step, default path", e)):
        print(f"{name:<40}{rate:>10,.0f}{1e6 / rate:>9.1f}{rate / b:>8.2f}")
    print(f"(ratio of medians over {args.repeats} rounds; per round "
          + ", ".join(f"{x / y:.3f}" for x, y in zip(env, bare, strict=True)) + ")")


if __name__ == "__main__":
    main()
