"""One policy's episode on an ``EpisodeSpec``, scored.

The policy sees only the env's observations; ground truth (the true slope under each landing,
world positions) is read here, for scoring only.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .spec import EpisodeSpec

__all__ = ["run_policy_episode"]


def run_policy_episode(policy, spec: EpisodeSpec, record: bool = False, video: bool = False,
                       env_kwargs: dict | None = None) -> dict[str, Any]:
    """One episode of ``policy`` (anything with an SB3 ``predict`` of the raw observation) on
    ``spec``, with the policy's own env settings (``env_kwargs``); scored."""
    import gymnasium as gym

    from ..observation import observation_field
    from ..simulation import LandingTracker, stick_points

    kwargs = {**(env_kwargs or {}), **spec.conditions}
    if video:
        kwargs.update(render_mode="rgb_array", width=480, height=270)
    env = gym.make("BipedSlope-v0", **kwargs)
    base = env.unwrapped
    obs, info = env.reset(seed=spec.seed, options={"terrain": spec.terrain})
    sim = base.sim
    landings = LandingTracker(sim)
    truths = landings.truths
    cog_sq, torso_sq, n = 0.0, 0.0, 0
    series: dict[str, list] = {k: [] for k in ("t", "gains", "estimate_deg", "true_deg",
                                                "cog_err_m", "torso_deg")}
    sticks, frames = [], []
    total = 0.0
    state, start = None, np.ones(1, dtype=bool)  # a recurrent policy's memory, carried along
    while True:
        action, state = policy.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros(1, dtype=bool)
        obs, r, term, trunc, info = env.step(action)
        total += r
        p = sim.plant
        landings.update()
        ex, ey = observation_field(obs, "cog_error_m")
        cog_sq += ex * ex + ey * ey
        torso_sq += math.degrees(p.torso_pitch_rad()) ** 2
        n += 1
        if record:
            series["t"].append(p.time)
            series["gains"].append(list(info["gains"].values()))
            series["estimate_deg"].append(info["slope_estimate_deg"])
            series["true_deg"].append(info["true_slope_deg"])
            series["cog_err_m"].append((float(ex), float(ey)))
            series["torso_deg"].append(math.degrees(p.torso_pitch_rad()))
            sticks.append(stick_points(p))
        if video:
            frames.append(env.render())
        if term or trunc:
            break
    env.close()
    on_slope = [abs(t.error_deg) for t in truths if t.both_on_slope]
    all_err = [abs(t.error_deg) for t in truths]
    course = base.course_steps
    out = {
        "label": spec.label, "cell": spec.cell, "seed": spec.seed,
        **({"group": spec.group} if spec.group else {}),
        "terrain": list(spec.terrain.segments),
        "conditions": dict(spec.conditions),
        "success": bool(info["steps_completed"] >= course and not info["fallen"]),
        "fallen": bool(info["fallen"]), "fall_reason": info["fall_reason"],
        "steps": int(info["steps_completed"]), "distance_m": float(info["distance_m"]),
        "time_s": float(info["time_s"]), "return": float(total),
        # estimate error at landings with both feet on the slope (all landings if none)
        "slope_error_deg": float(np.mean(on_slope or all_err)) if (on_slope or all_err)
        else float("nan"),
        "estimates_deg": [t.estimate_deg for t in truths],
        "cog_rms_m": math.sqrt(cog_sq / max(n, 1)),
        "torso_rms_deg": math.sqrt(torso_sq / max(n, 1)),
        "energy_j": float(info["energy_j"]),
        "gains_mean": {k: float(v) for k, v in info["gains"].items()} if not record else
        dict(zip(info["gains"], np.mean(series["gains"], axis=0).tolist(), strict=True)),
    }
    if record:
        out["series"] = series
        out["sticks"] = [s.tolist() for s in sticks]
    if video:
        out["frames"] = frames
        out["video_fps"] = float(base.metadata["render_fps"])
    return out
