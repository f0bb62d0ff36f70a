"""Benchmark policies over evaluation suites and score them (the engine behind evaluate.py).

A *suite* is a list of episode specs (terrain + task conditions). Every policy runs the same
seeded episodes, so their scores compare episode by episode. Ground truth (true slope, world
positions) is read here, for scoring only.

Suites: the terrain sets of ``terrain.SLOPE_SETS`` and the seeded random ``test`` set at the
paper's conditions; ``train`` (the training distribution, conditions included); and ``hard``,
which mixes the conditions where the hand-tuned gains struggle (fast gaits, a payload, a steep
slope).

Perturbed episodes (the default): a fixed terrain walked without noise gives the same episode
for every seed, so twelve "episodes" of a four-terrain set are four results counted three times
and a confidence interval over them means nothing (the first benchmark of issue 4 made exactly
that mistake). Each episode of a named suite therefore draws its own physical nuisances
(``PERTURBATION``): every slope's start and angle jittered, and the friction. Episodes are then
independent draws around the named terrains, and the intervals are honest. ``exact`` turns this
off (the paper's own case, bit for bit).

Sensor noise is not among the nuisances: measured on the paper's slope, 0.5 N of touch-force
noise makes the hand-tuned controller take single-tick spikes for landings (estimates up to 12°
off against 7.18°) unless the touch debounce is on (``RobotParams.touch_debounce_s``; 2 ms gives
the noise-free precision, ``benchmarks/sensor_noise.py``). The debounce is off by default, so
the published results stay reproducible, and the benchmark keeps exact sensors. The env's
``encoder_noise_rad`` and ``touch_noise_n`` conditions study noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .terrain import MIN_START_M, SLOPE_SETS, Terrain, sample_terrain, slope_set

__all__ = ["EpisodeSpec", "suite", "perturbed", "PERTURBATION", "SUITE_NAMES",
           "run_policy_episode", "aggregate", "wilson_interval", "paired_success"]


@dataclass(frozen=True)
class EpisodeSpec:
    terrain: Terrain
    conditions: dict = field(default_factory=dict)  # env kwargs with fixed values
    seed: int = 0
    label: str = ""


# physical nuisances drawn per episode of a named suite (``suite(..., perturb=True)``)
PERTURBATION = {
    "start_jitter_m": 0.02,  # every slope's start moves by up to this, either way [m]
    "angle_jitter_deg": 0.5,  # every non-flat segment's angle changes by up to this [deg]
    "friction": (0.8, 1.2),  # sliding friction, uniform in this range
}

_HARD = (
    ("T=1.0 s, flat", [], {"step_period_s": 1.0}),
    ("T=1.5 s, flat", [], {"step_period_s": 1.5}),
    ("5 kg, T=1.5 s, flat", [], {"step_period_s": 1.5, "payload_kg": 5.0}),
    ("+30 deg", [(0.22, 30.0)], {}),
    ("+15 deg, T=1.0 s", [(0.22, 15.0)], {"step_period_s": 1.0}),
    ("5 kg, +7.18 deg", [(0.22, 7.18)], {"payload_kg": 5.0}),
)

SUITE_NAMES = (*SLOPE_SETS, "test", "val", "train", "hard")


def suite(name: str, episodes: int, seed: int = 0, train_conditions: dict | None = None,
          perturb: bool = True) -> list[EpisodeSpec]:
    """``episodes`` seeded specs of a named suite (its terrains taken in turn).

    With ``perturb`` each episode of a named suite (not ``train``, which is random anyway) gets
    its own draw of ``PERTURBATION``; without it, the terrains and conditions are exact.
    """
    specs = _suite(name, episodes, seed, train_conditions)
    if not perturb or name == "train":
        return specs
    rng = np.random.default_rng([seed, 1])  # its own stream: the exact specs stay the same
    return [perturbed(spec, rng) for spec in specs]


def perturbed(spec: EpisodeSpec, rng: np.random.Generator) -> EpisodeSpec:
    """``spec`` with one draw of ``PERTURBATION`` (terrain jitter and friction)."""
    p = PERTURBATION
    segments, x_prev = [], MIN_START_M
    for x, a in spec.terrain.segments:
        x = max(x + rng.uniform(-p["start_jitter_m"], p["start_jitter_m"]), x_prev)
        a = a + rng.uniform(-p["angle_jitter_deg"], p["angle_jitter_deg"]) if a != 0.0 else 0.0
        segments.append((round(x, 4), round(a, 3)))
        x_prev = x + 0.01
    cond = {"friction": round(float(rng.uniform(*p["friction"])), 3), **spec.conditions}
    return EpisodeSpec(Terrain(segments), cond, spec.seed, spec.label)


def _suite(name: str, episodes: int, seed: int,
           train_conditions: dict | None) -> list[EpisodeSpec]:
    if episodes < 1:
        raise ValueError(f"episodes = {episodes}: must be >= 1")
    rng = np.random.default_rng(seed)
    seeds = rng.integers(0, 2**31 - 1, episodes)
    if name == "hard":
        return [EpisodeSpec(Terrain(_HARD[i % len(_HARD)][1]), dict(_HARD[i % len(_HARD)][2]),
                            int(seeds[i]), _HARD[i % len(_HARD)][0]) for i in range(episodes)]
    if name == "train":
        cond = dict(train_conditions or {})
        specs = []
        for i in range(episodes):
            drawn = {k: (float(rng.uniform(*v)) if isinstance(v, (tuple, list)) else v)
                     for k, v in cond.items() if k != "slope_set"}
            specs.append(EpisodeSpec(sample_terrain(rng), drawn, int(seeds[i]), "train"))
        return specs
    if name not in SUITE_NAMES:
        raise ValueError(f"unknown slope set {name!r}: choose one of {', '.join(SUITE_NAMES)}")
    terrains = slope_set(name, n_random=max(episodes, 8)) if name in ("test", "val") else \
        slope_set(name)
    return [EpisodeSpec(terrains[i % len(terrains)], {}, int(seeds[i]),
                        _label(terrains[i % len(terrains)])) for i in range(episodes)]


def _label(t: Terrain) -> str:
    return ",".join(f"{x:g}:{a:g}" for x, a in t.segments) or "flat"


def run_policy_episode(policy, spec: EpisodeSpec, normalize_obs=None, record: bool = False,
                       video: bool = False, env_kwargs: dict | None = None) -> dict[str, Any]:
    """One episode of ``policy`` (anything with an SB3 ``predict``) on ``spec``; scored."""
    import gymnasium as gym

    from .run import step_truth, stick_points

    kwargs = {**(env_kwargs or {}), **spec.conditions}
    if video:
        kwargs.update(render_mode="rgb_array", width=480, height=270)
    env = gym.make("BipedSlope-v0", **kwargs)
    base = env.unwrapped
    obs, info = env.reset(seed=spec.seed, options={"terrain": spec.terrain})
    sim = base.sim
    support_start = sim.plant.sole_point("LR"[sim.walker.support])
    n_rec, truths = 0, []
    cog_sq, torso_sq, n = 0.0, 0.0, 0
    series: dict[str, list] = {k: [] for k in ("t", "gains", "estimate_deg", "true_deg",
                                                "cog_err_m", "torso_deg")}
    sticks, frames = [], []
    total = 0.0
    while True:
        o = obs if normalize_obs is None else normalize_obs(obs)
        action, _ = policy.predict(o, deterministic=True)
        obs, r, term, trunc, info = env.step(action)
        total += r
        w, p = sim.walker, sim.plant
        if len(w.records) > n_rec:
            n_rec = len(w.records)
            truths.append(step_truth(sim, w.records[-1], support_start))
            support_start = p.sole_point("LR"[w.support])
        ex, ey = obs[25], obs[26]
        cog_sq += ex * ex + ey * ey
        torso_sq += math.degrees(float(p.data.qpos[2])) ** 2
        n += 1
        if record:
            series["t"].append(p.time)
            series["gains"].append(list(info["gains"].values()))
            series["estimate_deg"].append(info["slope_estimate_deg"])
            series["true_deg"].append(info["true_slope_deg"])
            series["cog_err_m"].append((float(ex), float(ey)))
            series["torso_deg"].append(math.degrees(float(p.data.qpos[2])))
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
        "label": spec.label, "seed": spec.seed, "terrain": list(spec.terrain.segments),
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
    return out


def wilson_interval(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a success rate k/n."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    den = 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, c - h), min(1.0, c + h))


def paired_success(records: list[dict], reference: list[dict]) -> dict:
    """Exact McNemar test of two policies' successes on the same episodes.

    ``wins``: episodes this policy completed and the reference did not; ``losses`` the
    reverse. Under "neither is better" each discordant episode is a fair coin, so the two-sided
    p-value is a binomial test of ``wins`` out of ``wins + losses``. Paired, this sees a
    difference that two overlapping Wilson intervals cannot.
    """
    if [r["seed"] for r in records] != [r["seed"] for r in reference]:
        raise ValueError("paired_success needs the same episodes for both policies")
    wins = sum(a["success"] and not b["success"] for a, b in zip(records, reference, strict=True))
    losses = sum(b["success"] and not a["success"]
                 for a, b in zip(records, reference, strict=True))
    from scipy import stats

    p = stats.binomtest(wins, wins + losses).pvalue if wins + losses else 1.0
    return {"wins": int(wins), "losses": int(losses), "p_value": float(p)}


def _mean_ci(values) -> tuple[float, float]:
    v = np.asarray([x for x in values if np.isfinite(x)], dtype=float)
    if len(v) == 0:
        return float("nan"), float("nan")
    if len(v) == 1:
        return float(v[0]), float("nan")
    from scipy import stats

    half = stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v))
    return float(v.mean()), float(half)


def aggregate(policy: str, slope_set_name: str, records: list[dict]) -> dict:
    """One results row: success rate with its 95% interval, and means with 95% half-widths."""
    k = sum(r["success"] for r in records)
    row = {"policy": policy, "slope_set": slope_set_name, "episodes": len(records),
           "success_rate": k / len(records), "success_ci95": list(wilson_interval(k, len(records)))}
    for key in ("distance_m", "slope_error_deg", "cog_rms_m", "torso_rms_deg", "energy_j",
                "return"):
        mean, half = _mean_ci([r[key] for r in records])
        row[key] = mean
        row[f"{key}_ci95"] = half
    names = records[0]["gains_mean"].keys()
    row["gains_mean"] = {g: float(np.mean([r["gains_mean"][g] for r in records])) for g in names}
    return row
