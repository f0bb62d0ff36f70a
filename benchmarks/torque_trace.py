"""Every torque of every tick of a few recorded episodes: the check that a refactor changed nothing.

    python benchmarks/torque_trace.py --out before.npz      # on the old code
    python benchmarks/torque_trace.py --out after.npz       # on the new code
    python benchmarks/torque_trace.py --compare before.npz after.npz

Episodes: the paper's case, -7.18 deg and flat (10 steps each, the standalone controller,
tick by tick), and env episodes of up to 120 decisions with seeded random actions (within ±0.3):
one drawing the training distribution with encoder and touch noise (tick by tick), one on
``mixed`` with a 5 kg payload at T = 1.5 s, one deciding per step with a load picked up
mid-course, and one over a slippery patch (those three through the compiled loop).
Recorded per episode: the torques of every tick, the landing estimates and times, and the final
state. ``--compare`` prints the largest difference of each array and exits 1 unless all are 0.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from biped_slope_env.params import DEFAULT_PARAMS
from biped_slope_env.simulation import Simulation
from biped_slope_env.terrain import Terrain

TERRAINS = {"paper": [(0.22, 7.18)], "down": [(0.22, -7.18)], "flat": []}
ENV_EPISODES = {
    "env_noise": ({"slope_set": "train", "step_period_s": (1.5, 3.0), "payload_kg": (0.0, 4.0),
                   "encoder_noise_rad": 1e-4, "touch_noise_n": 0.2}, 7),
    "env_mixed": ({"slope_set": "mixed", "step_period_s": 1.5, "payload_kg": 5.0}, 3),
    # one decision per step, a load picked up at the 4th landing, the step observations
    "env_pickup": ({"slope_set": "mixed", "decision": "step", "controller_obs": True,
                    "step_obs": True, "course_steps": 14, "step_period_s": 1.8,
                    "payload_kg": 0.5, "payload_add_kg": 4.0, "payload_add_step": 4}, 5),
    # a slippery patch under the course
    "env_patch": ({"slope_set": "uphill", "decision": "step", "course_steps": 14,
                   "step_period_s": 2.0, "patch_friction": 0.2, "patch_start_m": 0.4,
                   "patch_length_m": 0.4}, 11),
}


def _walk(name: str, segments) -> dict[str, np.ndarray]:
    sim = Simulation(DEFAULT_PARAMS, Terrain(segments))
    taus = []
    t_end = DEFAULT_PARAMS.gait.course_time_limit_s(10)
    while sim.time < t_end and len(sim.walker.records) < 10:
        taus.append(sim.tick().copy())
    return _pack(name, sim, np.array(taus))


def _env_episode(name: str, kwargs: dict, seed: int) -> dict[str, np.ndarray]:
    import gymnasium as gym

    import biped_slope_env  # noqa: F401

    env = gym.make("BipedSlope-v0", **kwargs)
    env.reset(seed=seed)
    sim = env.unwrapped.sim
    if hasattr(sim, "record_torques"):
        taus = sim.record_torques()  # every tick's, whichever loop runs them
    else:  # code from before the compiled loop: every tick goes through Simulation.tick
        taus, tick = [], sim.tick
        sim.tick = lambda: taus.append(tick().copy()) or taus[-1]
    rng = np.random.default_rng(seed)
    obs = []
    for _ in range(120):
        o, _, term, trunc, _ = env.step(rng.uniform(-0.3, 0.3, 6).astype(np.float32))
        obs.append(o)
        if term or trunc:
            break
    out = _pack(name, sim, np.array(taus))
    out[f"{name}/obs"] = np.array(obs)
    env.close()
    return out


def _pack(name: str, sim: Simulation, taus: np.ndarray) -> dict[str, np.ndarray]:
    recs = sim.walker.records
    return {f"{name}/tau": taus,
            f"{name}/estimates": np.array([r.estimate_deg for r in recs]),
            f"{name}/heel_strike": np.array([r.heel_strike_deg for r in recs]),
            f"{name}/t_land": np.array([r.t_land_s for r in recs]),
            f"{name}/qpos": sim.plant.data.qpos.copy(), f"{name}/qvel": sim.plant.data.qvel.copy()}


def record() -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {}
    for name, segs in TERRAINS.items():
        arrays.update(_walk(name, segs))
    for name, (kwargs, seed) in ENV_EPISODES.items():
        arrays.update(_env_episode(name, kwargs, seed))
    return arrays


def compare(a_path: str, b_path: str) -> int:
    a, b = np.load(a_path), np.load(b_path)
    worst = 0.0
    for key in sorted(set(a.files) | set(b.files)):
        if key not in a.files or key not in b.files or a[key].shape != b[key].shape:
            print(f"{key}: missing or shapes differ")
            worst = np.inf
            continue
        d = float(np.max(np.abs(a[key] - b[key]))) if a[key].size else 0.0
        worst = max(worst, d)
        print(f"{key}: {a[key].shape} max |difference| = {d:g}")
    print("bit-identical" if worst == 0.0 else f"DIFFERENT (max {worst:g})")
    return 0 if worst == 0.0 else 1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", help="write the traces to this .npz")
    ap.add_argument("--compare", nargs=2, metavar=("A", "B"), help="compare two trace files")
    args = ap.parse_args(argv)
    if args.compare:
        return compare(*args.compare)
    if not args.out:
        ap.error("give --out or --compare")
    arrays = record()
    np.savez(args.out, **arrays)
    print(f"wrote {args.out}: {sum(v.size for k, v in arrays.items() if k.endswith('/tau'))} "
          "torques")
    return 0


if __name__ == "__main__":
    sys.exit(main())
