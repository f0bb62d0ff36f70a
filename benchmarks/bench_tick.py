"""Speed of one control tick, measured in one run and reported as ratios to a bare mj_step.

    python benchmarks/bench_tick.py [--ticks 20000] [--repeats 5] [--segments 1 4 7]

- ``mj_step``: MuJoCo's C loop (``mj_step(m, d, nstep)``) on the walking robot's model;
- ``physics replay``: one ``mj_step`` per tick from Python, replaying a real walk's torques
  from the same state (the physics' cost while walking: its contact set changes);
- ``controller``: ``Walker.step`` alone, on sensor readings of a real walk;
- ``full tick, tick by tick``: sensors -> controller -> torques -> ``mj_step`` from Python
  (``Simulation.tick``, what runs with sensor noise);
- ``full tick, compiled loop``: the same ticks in batches of 20 between fall checks
  (``Simulation.run``, the env's loop: ``fastloop``);
- ticks/s of the full tick against the number of terrain segments (must stay flat).

Each measurement walks the paper's slope from the same state; they alternate, and the medians
of ``--repeats`` rounds are reported: ratios hold on a noisy machine where absolute numbers do
not.
"""

from __future__ import annotations

import argparse
import statistics
import time

import mujoco
import numpy as np

from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.simulation import Simulation
from biped_slope_env.terrain import Terrain


def _walking_sim(segments=((0.22, 7.18),), warm_s: float = 4.0) -> Simulation:
    sim = Simulation(DEFAULT_PARAMS, Terrain(list(segments)))
    for _ in range(int(warm_s / DEFAULT_PARAMS.sim.dt_s)):  # into a swing, JIT warm
        sim.tick()
    return sim


def bare_mj_step(n: int) -> float:
    sim = _walking_sim()
    m, d = sim.plant.model, sim.plant.data
    d.ctrl[:] = sim.walker.dob.tau  # hold the last torques (the robot keeps standing briefly)
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, n)
    return n / (time.perf_counter() - t0)


def physics_replay(n: int) -> float:
    sim = _walking_sim()
    m, d = sim.plant.model, sim.plant.data
    start = mujoco.MjData(m)
    mujoco.mj_copyData(start, m, d)
    taus = np.array([sim.tick().copy() for _ in range(n)])
    mujoco.mj_copyData(d, m, start)
    ctrl, step = d.ctrl, sim.plant.advance
    t0 = time.perf_counter()
    for tau in taus:
        ctrl[:] = tau
        step()
    return n / (time.perf_counter() - t0)


def controller_only(n: int) -> float:
    sim = _walking_sim()
    p, w = sim.plant, sim.walker
    qs, qds, touches, ts = [], [], [], []
    for _ in range(n):  # record real sensor readings first
        qs.append(p.q.copy())
        qds.append(p.qd.copy())
        touches.append(p.touch.copy())
        ts.append(p.data.time)
        sim.tick()
    sim2 = _walking_sim()
    w = sim2.walker
    t0 = time.perf_counter()
    for i in range(n):
        w.step(ts[i], qs[i], qds[i], touches[i])
    return n / (time.perf_counter() - t0)


def full_tick(n: int, segments=((0.22, 7.18),)) -> float:
    sim = _walking_sim(segments)
    tick = sim.tick
    t0 = time.perf_counter()
    for _ in range(n):
        tick()
    return n / (time.perf_counter() - t0)


def compiled_loop(n: int, segments=((0.22, 7.18),)) -> float:
    sim = _walking_sim(segments)
    if sim._fast is None:
        raise SystemExit("the compiled loop is not built (biped_slope_env._fastloop): "
                         "reinstall with a C compiler")
    t0 = time.perf_counter()
    fell = sim.run(n)  # the env's loop: fall checks every 20 ticks
    rate = n / (time.perf_counter() - t0)
    if fell:
        raise SystemExit(f"the walk fell ({sim.fall_reason}): the measurement is void")
    return rate


def median_rate(fn, repeats: int, *args) -> float:
    return statistics.median(fn(*args) for _ in range(repeats))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--ticks", type=int, default=20000, help="ticks per measurement")
    ap.add_argument("--repeats", type=int, default=5, help="repeats (the median is reported)")
    ap.add_argument("--segments", type=int, nargs="*", default=[1, 4, 7],
                    help="terrain segment counts for the scaling figure")
    args = ap.parse_args()
    n, r = args.ticks, args.repeats
    fns = {"bare mj_step (C loop)": bare_mj_step, "physics replay (walking)": physics_replay,
           "controller alone": controller_only, "full tick, tick by tick": full_tick,
           "full tick, compiled loop": compiled_loop}
    rates: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(r):  # alternate, so that a slow spell of the machine hits every one
        for name, fn in fns.items():
            rates[name].append(fn(n))
    med = {name: statistics.median(v) for name, v in rates.items()}
    bare, full = med["bare mj_step (C loop)"], med["full tick, compiled loop"]
    dt = DEFAULT_PARAMS.sim.dt_s
    print(f"{'measurement':<28}{'ticks/s':>12}{'us/tick':>10}{'x bare':>9}{'x real time':>13}")
    for name, rate in med.items():
        print(f"{name:<28}{rate:>12,.0f}{1e6 / rate:>10.1f}{rate / bare:>9.2f}{rate * dt:>13.1f}")
    print("\nfull tick against terrain segments (must stay flat):")
    rng = np.random.default_rng(0)
    for k in args.segments:
        xs = np.sort(rng.uniform(0.3, 5.0, k)).round(3)
        segs = [(float(x), float(a)) for x, a in zip(xs, rng.uniform(-5, 5, k).round(2),
                                                       strict=True)]
        segs[0] = (0.22, 7.18)
        rate = median_rate(compiled_loop, r, n, tuple(segs))
        print(f"  {k} segments: {rate:,.0f} ticks/s ({rate / full:.2f} x the 1-segment run)")


if __name__ == "__main__":
    main()
