"""The hand-tuned controller under touch-force noise, with and without a touch debounce.

    python benchmarks/sensor_noise.py [--seeds 5] [--steps 10] [--workers 2]

Walks the paper's case (+7.18° from 0.22 m) with Gaussian noise on the four touch forces
(``Simulation.set_sensor_noise``) for each noise level, debounce time
(``RobotParams.touch_debounce_s``) and seed. Reports, per setting: falls, steps walked, and
the slope estimate's error at the landings where both feet stand on the slope (its mean and
largest absolute value, and how many estimates are more than 1° off: spikes taken for landings).
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np
from tqdm import tqdm

from agents.harness.workers import process_pool
from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.simulation import Simulation, run_episode
from biped_slope_env.terrain import Terrain

PAPER = Terrain([(0.22, 7.18)])
NOISE_N = (0.0, 0.5, 1.0)  # touch-force noise std [N] (the threshold is 2 N)
DEBOUNCE_S = (0.0, 0.001, 0.002, 0.005)


def one(args):
    noise_n, debounce_s, seed, steps = args
    params = replace(DEFAULT_PARAMS, robot=replace(DEFAULT_PARAMS.robot,
                                                   touch_debounce_s=debounce_s))
    sim = Simulation(params, PAPER)
    sim.set_sensor_noise(np.random.default_rng(seed), 0.0, noise_n)
    sim, log = run_episode(params, PAPER, steps=steps, sim=sim)
    on_slope = [t.error_deg for t in log.truth if t.both_on_slope]
    return dict(noise=noise_n, debounce=debounce_s, seed=seed, fallen=log.fallen,
                steps=log.steps, bad=sum(abs(e) > 1.0 for e in on_slope), errors=on_slope)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--seeds", type=int, default=5, help="episodes per setting")
    ap.add_argument("--steps", type=int, default=10, help="steps per episode")
    ap.add_argument("--workers", type=int, default=2, help="processes")
    args = ap.parse_args()
    jobs = [(n, d, s, args.steps) for n in NOISE_N for d in DEBOUNCE_S
            for s in range(1, args.seeds + 1) if n > 0 or s == 1]  # noise-free: one is enough
    with process_pool(args.workers) as ex:
        rows = list(tqdm(ex.map(one, jobs), total=len(jobs), desc="episodes"))
    print("| touch noise [N] | debounce [ms] | episodes | falls | steps walked | "
          "estimates on slope | > 1° off | mean abs error [deg] | max abs error [deg] |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for n in NOISE_N:
        for d in DEBOUNCE_S:
            rs = [r for r in rows if r["noise"] == n and r["debounce"] == d]
            err = np.abs(np.concatenate([r["errors"] for r in rs]))
            print(f"| {n:.1f} | {1000 * d:g} | {len(rs)} | {sum(r['fallen'] for r in rs)} | "
                  f"{sum(r['steps'] for r in rs)} | {len(err)} | {sum(r['bad'] for r in rs)} | "
                  + (f"{err.mean():.2f} | {err.max():.2f} |" if err.size else "- | - |"))


if __name__ == "__main__":
    main()
