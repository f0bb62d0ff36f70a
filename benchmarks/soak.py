"""Soak test: many episodes with random actions over random terrains and task conditions.

    python benchmarks/soak.py --episodes 1000 --max-decisions 40 --seed 0

Reports crashes (exceptions), non-finite observations or rewards, simulation faults that ended
episodes cleanly, and the process's resident memory (RSS) over the run: it must not grow.
"""

from __future__ import annotations

import argparse
import json
import time
import traceback

import gymnasium as gym
import numpy as np
from tqdm import tqdm

import biped_slope_env  # noqa: F401
from biped_slope_env.terrain import sample_terrain


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--max-decisions", type=int, default=40,
                    help="cut each episode after this many decisions (0: run to the end)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None, help="also write the report here")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    env = gym.make("BipedSlope-v0", step_period_s=(1.0, 3.0), payload_kg=(0, 8),
                   friction=(0.4, 1.5), model_mass_scale=(0.8, 1.2),
                   encoder_noise_rad=(0, 0.002), touch_noise_n=(0, 5),
                   dob_inertia_scale=(0.5, 1.5))
    crashes, nonfinite, unstable, falls, decisions = 0, 0, 0, 0, 0
    rss = [(0, rss_mb())]
    t0 = time.time()
    for ep in tqdm(range(args.episodes), desc="soak"):
        try:
            terrain = sample_terrain(rng, n_segments=(0, 3), angle_deg=(-20, 20))
            obs, _ = env.reset(seed=int(rng.integers(2**31)), options={"terrain": terrain})
            for _ in range(args.max_decisions or 10**9):
                a = rng.uniform(-1.5, 1.5, 6).astype(np.float32)  # some out of range
                obs, r, term, trunc, info = env.step(a)
                decisions += 1
                nonfinite += int(not (np.all(np.isfinite(obs)) and np.isfinite(r)))
                if term or trunc:
                    unstable += int(info["sim_unstable"])
                    falls += int(info["fallen"])
                    break
        except Exception:  # noqa: BLE001  (counted and printed: the point of a soak)
            crashes += 1
            traceback.print_exc()
        if (ep + 1) % 100 == 0:
            rss.append((ep + 1, rss_mb()))
    report = {"episodes": args.episodes, "decisions": decisions, "crashes": crashes,
              "nonfinite": nonfinite, "falls": falls, "sim_unstable": unstable,
              "rss_mb": rss, "rss_growth_mb_after_100": rss[-1][1] - rss[1][1] if len(rss) > 2
              else float("nan"), "wall_s": time.time() - t0}
    print(json.dumps(report, indent=2))
    if args.json:
        from biped_slope_env.fileio import atomic_write_text

        atomic_write_text(args.json, json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
