"""``BipedSlope-v0``: the paper's walking controller with its gains as actions.

The env composes: terrain and robot model -> plant (MuJoCo) -> sensors -> controller -> torques
-> plant (``simulation.Simulation``). It adds the actions (residuals on the gains), the observation
(``observation``), the reward (``rewards``), the task conditions and their mid-course events
(``conditions``) and the pictures (``rendering``). The reference tables are in the class
docstring.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import observation
from .conditions import (
    CONDITIONS,
    ConditionRanges,
    PayloadPickup,
    check_condition,
    conditions_table,
    friction_patch,
    parse_range,
)
from .controller.walker import Phase, Walker
from .observation import (
    CONTROLLER_OBS_SIZE,
    CONTROLLER_OBSERVATION_STRUCTURE,
    OBS_SIZE,
    OBSERVATION_STRUCTURE,
    STEP_OBS_SIZE,
    STEP_OBSERVATION_FIELDS,
    STEP_OBSERVATION_STRUCTURE,
    StepSummary,
    observation_field,
)
from .params import DEFAULT_PARAMS, TUNABLE_GAINS, Params
from .rendering import Renderer, has_display
from .rewards import DEFAULT_REWARD_WEIGHTS, REWARD_TERMS, reward_terms
from .rewards import reward_weights as checked_weights
from .simulation import Simulation
from .terrain import MAX_ANGLE_DEG, TRAIN_ANGLE_DEG, Terrain, sample_terrain
from .terrain import slope_set as _slope_set

__all__ = ["BipedSlopeEnv", "GAIN_NAMES", "DECISIONS", "OBSERVATION_STRUCTURE",
           "CONTROLLER_OBSERVATION_STRUCTURE", "STEP_OBSERVATION_STRUCTURE",
           "STEP_OBSERVATION_FIELDS", "OBS_SIZE", "CONTROLLER_OBS_SIZE", "STEP_OBS_SIZE",
           "observation_field", "REWARD_TERMS", "DEFAULT_REWARD_WEIGHTS", "CONDITIONS",
           "check_condition", "RESET_OPTIONS"]

# the action's entries: residuals on these gains (params.TUNABLE_GAINS, fields of Gains)
GAIN_NAMES = TUNABLE_GAINS
# a decision every decision_period_s; one per gait step (at each landing); or at each landing
# and, on an early contact, at the start of the arc (the first decision period in it)
DECISIONS = ("period", "step", "arc")
# what ``reset(options=...)`` takes: one episode's ground, and task conditions fixed for it
RESET_OPTIONS = ("terrain", "conditions")


class BipedSlopeEnv(gym.Env):
    r"""Learned gain tuning of a classical biped walking controller over unknown slopes.

    A 6-DOF planar biped (Table 1 of the paper, floating base, torque-limited motors, contact
    and friction only) walks with the paper's controller: a swing-tip trajectory and PD (Eq.
    2-4), the pseudo-inverse plus a null-space vector from five performance functions (Eq.
    5-12), an arched reference on early toe or heel contact (Eq. 13-18), the slope estimate at
    landing (Eq. 19) rotating the next step (Eq. 20), and a disturbance observer per joint. The
    policy retunes the controller's gains online; the zero action is exactly the hand-tuned
    controller. The ground is drawn anew every episode and is unknown to both.

    ## Action space
    ``Box(-1, 1, (6,), float32)``: residuals on the gains, applied multiplicatively,
    ``gain_i = hand_tuned_i × gain_ratio ** a_i`` (``gain_ratio`` = 4: a = ±1 is ×4 or ÷4),
    held for one decision period (default 0.1 s = 200 control ticks of 0.5 ms).

    | index | gain | what it weighs (hand-tuned value) |
    |---|---|---|
    | 0 | k1 | damping, Eq. 6 (20) |
    | 1 | k2 | COG height, Eq. 7 (2e5) |
    | 2 | k3 | COG x at the feet's midpoint, Eq. 8 (1e4) |
    | 3 | k4 | torso upright, Eq. 9 (400) |
    | 4 | k5 | swing-foot link upright, Eq. 11 (1600) |
    | 5 | ω_ref | arched reference's angular velocity, Eq. 13-18 (0.4 rad/s) |

    Finite values outside [-1, 1] are clipped (counted in ``info["actions_clipped"]``); NaN or
    infinite entries raise ``ValueError`` naming the entry; a wrong shape raises ``ValueError``.

    ## Observation space
    ``Box(low, high, (35,), float32)``: only what the robot knows (encoders, touch sensors, its
    gait state, its own estimate and tracking errors, the gains in force); never the true slope
    or the simulator's world state. Layout in ``OBSERVATION_STRUCTURE``; every bound is finite
    (``observation.OBSERVATION_BOUNDS``) and the observation is clipped to it:

{OBSERVATION_TABLE}

    The hinges have no stops and the velocities no hard limit: there the bound lies far beyond
    what a walk reaches before it falls (on random gains over the training distribution the
    joints stay within 2.4 rad and their velocities within 10 rad/s).

    With ``controller_obs=True`` (``Box(low, high, (42,))``), two things the controller itself
    knows are appended (``CONTROLLER_OBSERVATION_STRUCTURE``): its gait period T [s] (35, within
    [0.8, 5]), and its six disturbance observers' estimates τ̂ over the torque limits (36-41,
    physical order, ±20), which carry the load of a payload or a slope.

    ## Rewards
    The sum of the terms below (weights in ``reward_weights``), each returned in ``info`` as
    ``reward_<term>``:

    | term | per decision period |
    |---|---|
    | progress | +w × hip advance along x [m] |
    | alive | +w while not fallen |
    | torso | -w × (true torso pitch [rad])² |
    | cog | -w × |the controller's COG error| / 1 cm |
    | energy | -w × Σ_j |τ_j q̇_j| dt over the period [J] |
    | action_rate | -w × |a - a_prev|² |
    | fall | -w once, when the episode ends in a fall |
    | success | +w once, when the course is completed (default 0) |
    | stall | -w once, when the time limit ends the episode (default 0) |

    With ``decision="step"`` a decision is one gait step: the action's gains hold until the
    next landing (or the end), and the torso and COG terms are the means over the step's
    decision periods. ``decision="arc"`` adds a decision when an early toe or heel contact
    starts the arc (Eq. 13-18), at the end of the first decision period in it: a step is then
    one decision (no arc) or two (swing, then arc to landing). ``terminate_on_success=True``
    ends a completed course as *terminated* (nothing to bootstrap beyond it); only the time
    limit is then a truncation.

    ``reset(options={"terrain": [(x_start_m, angle_deg), ...]})`` fixes one episode's ground,
    ``options={"conditions": {name: value}}`` fixes some of its task conditions; any other key
    raises ``ValueError``.

    ## Copies
    The env pickles (``pickle``, ``cloudpickle``) and deep-copies: a copy carries the MuJoCo
    state, the controller's workspace and the random generators, and steps bit-identically to
    the original from the state it was copied in. A copy with a render mode opens its own
    context when it first renders.

    ## Episode end
    *Terminated* on a fall: the hip closer than 0.22 m to the ground beneath it, the torso
    tilted beyond 45°, a body other than a sole touching the ground, or the simulation going
    unstable (non-finite state or MuJoCo's bad-acceleration warning; ``info["sim_unstable"]``).
    *Truncated* at the end of the course (``course_steps`` steps landed, default 10) or after
    ``time_limit_s`` (default: enough for the course at the episode's step period). This is the
    one time limit: the registration adds no ``TimeLimit`` wrapper, so a longer course or a
    slower gait gets the time it needs.

    ## Arguments
    ``gymnasium.make("BipedSlope-v0", **kwargs)``; the task conditions (``conditions.
    CONDITION_LIST``, each a number or a (low, high) range drawn per episode) are keyword
    arguments too:

    | argument | default | meaning |
    |---|---|---|
    | slope_set | "train" | a named terrain set, or "train" (the random distribution) |
    | train_angle_deg | (-15, 15) | angles [deg] of the random terrains ("train", "val"), or one |
    | decision_period_s | 0.1 | how long each action's gains are held |
    | gain_ratio | 4.0 | r in gain = hand-tuned × r^a |
    | course_steps | 10 | steps that complete the course |
    | time_limit_s | None | truncation time (None: derived from the step period) |
{CONDITIONS_TABLE}
    | reward_weights | None | overrides of ``DEFAULT_REWARD_WEIGHTS`` |
    | controller_obs | False | append T and the DOB's estimates to the observation |
    | step_obs | False | also append what the last step taught (``STEP_OBSERVATION_FIELDS``) |
    | decision | "period" | "period", "step" (at each landing) or "arc" (also at an arc's start) |
    | terminate_on_success | False | a completed course is terminated, not truncated |
    | render_mode | None | "rgb_array", or "human" where a display is set |
    | width, height | 640, 360 | rendered frame size |

    ## Version history
    - v0: the environment as documented here. Every option defaults to the paper's setting
      (a decision every 0.1 s, 35 observations, T = 3 s, no payload, friction 1).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}  # per instance: below

    def __init__(self, slope_set: str = "train", train_angle_deg=TRAIN_ANGLE_DEG,
                 decision_period_s: float = 0.1, gain_ratio: float = 4.0,
                 course_steps: int = 10, time_limit_s: float | None = None,
                 reward_weights: dict | None = None, controller_obs: bool = False,
                 step_obs: bool = False, decision: str = "period",
                 terminate_on_success: bool = False, render_mode: str | None = None,
                 width: int = 640, height: int = 360, params: Params = DEFAULT_PARAMS,
                 **conditions) -> None:
        super().__init__()
        unknown = sorted(set(conditions) - set(CONDITIONS))
        if unknown:
            import inspect

            allowed = [p for p in inspect.signature(type(self).__init__).parameters
                       if p not in ("self", "conditions")] + list(CONDITIONS)
            raise ValueError(f"BipedSlope-v0 got unknown argument(s) {unknown}; "
                             f"allowed: {', '.join(allowed)}")
        if not isinstance(params, Params):
            raise ValueError("params must be a biped_slope_env.params.Params")
        self.params = params
        dt = params.sim.dt_s
        if not (isinstance(decision_period_s, (int, float)) and dt <= decision_period_s <= 5.0):
            raise ValueError(f"decision_period_s = {decision_period_s!r}: must be in [{dt}, 5] s")
        self.n_ticks = max(1, int(round(decision_period_s / dt)))
        self.decision_period_s = self.n_ticks * dt
        # one frame per decision: a video plays in real time; "human" only where a window opens
        modes = ["human", "rgb_array"] if has_display() else ["rgb_array"]
        self.metadata = {**type(self).metadata, "render_modes": modes,
                         "render_fps": 1.0 / self.decision_period_s}
        if not (isinstance(gain_ratio, (int, float)) and 1.0 < gain_ratio <= 100.0):
            raise ValueError(f"gain_ratio = {gain_ratio!r}: must be in (1, 100]")
        self.gain_ratio = float(gain_ratio)
        if not (isinstance(course_steps, int) and 1 <= course_steps <= 100):
            raise ValueError(f"course_steps = {course_steps!r}: must be an integer in [1, 100]")
        self.course_steps = course_steps
        if time_limit_s is not None and not (isinstance(time_limit_s, (int, float))
                                             and time_limit_s > 0):
            raise ValueError(f"time_limit_s = {time_limit_s!r}: must be > 0 s or None")
        self.time_limit_s = time_limit_s
        self.train_angle_deg = parse_range("train_angle_deg", train_angle_deg, -MAX_ANGLE_DEG,
                                           MAX_ANGLE_DEG)
        self.slope_set_name = slope_set
        # "val" (model selection) follows the training range; "test" stays the benchmark's
        angles = self.train_angle_deg if slope_set == "val" else TRAIN_ANGLE_DEG
        self._terrains = None if slope_set == "train" else _slope_set(slope_set, angle_deg=angles)
        self._ranges = ConditionRanges(**conditions)
        self.conditions = self._ranges.ranges
        self.reward_weights = checked_weights(reward_weights)
        if render_mode is not None and render_mode not in type(self).metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: one of "
                             f"{type(self).metadata['render_modes']} or None")
        if render_mode == "human" and not has_display():
            raise ValueError("render_mode='human' needs a display; headless, use "
                             "render_mode='rgb_array' with MUJOCO_GL=egl")
        self.render_mode = render_mode
        if not (isinstance(width, int) and isinstance(height, int) and 16 <= width <= 4096
                and 16 <= height <= 4096):
            raise ValueError(f"width, height = {width!r}, {height!r}: integers in [16, 4096]")
        self.width, self.height = width, height
        if not isinstance(controller_obs, bool):
            raise ValueError(f"controller_obs = {controller_obs!r}: must be True or False")
        self.controller_obs = controller_obs
        if not isinstance(step_obs, bool) or (step_obs and not controller_obs):
            raise ValueError(f"step_obs = {step_obs!r}: True (with controller_obs=True) or False")
        self.step_obs = step_obs
        if decision not in DECISIONS:
            raise ValueError(f"decision = {decision!r}: one of {', '.join(DECISIONS)}")
        self.decision = decision
        if not isinstance(terminate_on_success, bool):
            raise ValueError(f"terminate_on_success = {terminate_on_success!r}: True or False")
        self.terminate_on_success = terminate_on_success
        n_obs = observation.observation_size(controller_obs, step_obs)
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        low, high = observation.observation_bounds(controller_obs, step_obs)
        self.observation_space = spaces.Box(low, high, (n_obs,), np.float32)
        self._hand = np.array([getattr(params.gains, n) for n in GAIN_NAMES])
        self.sim = Simulation(params)
        self._pictures = None if render_mode is None else Renderer(render_mode, width, height)
        self._episode: dict[str, Any] = {}
        self._action = np.zeros(6)
        self._obs = np.zeros(n_obs, dtype=np.float32)
        self._summary: StepSummary | None = None

    # --- episode set-up -------------------------------------------------------------------
    def _pick_terrain(self, options: dict | None) -> Terrain:
        if options and options.get("terrain") is not None:
            t = options["terrain"]
            return t if isinstance(t, Terrain) else Terrain(t)
        if self._terrains is None:
            return sample_terrain(self.np_random, angle_deg=self.train_angle_deg)
        return self._terrains[int(self.np_random.integers(len(self._terrains)))]

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if options is not None and not isinstance(options, dict):
            raise ValueError("options must be a dict, e.g. {'terrain': [(0.22, 7.18)]}")
        unknown = sorted(set(options or ()) - set(RESET_OPTIONS))
        if unknown:
            raise ValueError(f"reset(options=...) got unknown key(s) {unknown}; the keys are "
                             f"{', '.join(RESET_OPTIONS)}")
        fixed = (options or {}).get("conditions")
        if fixed is not None and not isinstance(fixed, dict):
            raise ValueError(f"options['conditions'] = {fixed!r}: a dict of condition names to "
                             f"numbers, e.g. {{'payload_kg': 3.0}}")
        terrain = self._pick_terrain(options)
        # this episode's conditions: drawn, then any the caller fixes
        cond = self._ranges.draw(self.np_random, (options or {}).get("conditions"))
        params = replace(self.params, gait=replace(self.params.gait, T_s=cond["step_period_s"]))
        sim = self.sim
        sim.params = params
        sim.walker = Walker(params, model_mass_scale=cond["model_mass_scale"],
                            dob_inertia_scale=cond["dob_inertia_scale"])
        sim.plant.set_payload(cond["payload_kg"])
        sim.plant.set_friction(cond["friction"], friction_patch(cond))
        sim.set_sensor_noise(np.random.default_rng(self.np_random.integers(2**63)),
                             cond["encoder_noise_rad"], cond["touch_noise_n"])
        sim.reset(terrain)
        limit = self.time_limit_s or params.gait.course_time_limit_s(self.course_steps)
        self._action[:] = 0.0
        self._episode = dict(terrain=terrain, conditions=cond, time_limit_s=limit,
                             hip_x0=sim.plant.hip_x_m(), energy_j=0.0, clipped=0,
                             pickup=PayloadPickup(cond))
        self._summary = StepSummary() if self.step_obs else None
        self._apply_gains(self._action)
        return self._observation(), self._info({t: 0.0 for t in REWARD_TERMS})

    # --- the step ---------------------------------------------------------------------------
    def _check_action(self, action) -> np.ndarray:
        if (type(action) is np.ndarray and action.shape == (6,)
                and action.dtype in (np.float32, np.float64)
                and np.isfinite(action).all() and -1.0 <= action.min()
                and action.max() <= 1.0):  # what a policy gives: nothing to clip or report
            return action.astype(np.float64)
        a = np.asarray(action)
        if a.shape != (6,):
            raise ValueError(f"action must have shape (6,), got {a.shape}")
        if not np.issubdtype(a.dtype, np.number) or np.issubdtype(a.dtype, np.complexfloating):
            raise ValueError(f"action must be real numbers, got dtype {a.dtype}")
        a = a.astype(np.float64)
        bad = ~np.isfinite(a)
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(f"action[{i}] ({GAIN_NAMES[i]}) is {a[i]}: actions must be finite")
        out = np.clip(a, -1.0, 1.0)
        self._episode["clipped"] += int(np.count_nonzero(out != a))
        return out

    def _apply_gains(self, a: np.ndarray) -> None:
        k = self._hand * self.gain_ratio ** a
        self.sim.walker.set_tunable_gains(k)  # GAIN_NAMES are params.TUNABLE_GAINS
        self._gains = k

    def _decision_over(self, landed0: int, in_arc0: bool) -> bool:
        """Whether this decision's gains have held long enough (``decision``)."""
        sim = self.sim
        return (self.decision == "period" or len(sim.walker.records) > landed0
                or sim.plant.data.time >= self._episode["time_limit_s"]
                or (self.decision == "arc" and not in_arc0
                    and sim.walker.phase == Phase.ARC))

    def step(self, action):
        if not self._episode:
            raise RuntimeError("call reset() before step()")
        a = self._check_action(action)
        a_prev = self._action.copy()
        self._action[:] = a
        self._apply_gains(a)
        sim, ep = self.sim, self._episode
        plant, walker = sim.plant, sim.walker
        hip_x = plant.hip_x_m()
        work0 = walker.mechanical_work_j
        landed0 = len(walker.records)
        in_arc0 = walker.phase == Phase.ARC
        chunks, torso_sq, cog_sum = 0, 0.0, 0.0
        while True:  # one decision period, or (decision="step"/"arc") until the next event
            fallen = sim.run(self.n_ticks)
            ep["pickup"].update(plant, len(walker.records))
            if fallen:
                break
            chunks += 1
            e = walker.tracking_errors()
            pitch = plant.torso_pitch_rad()
            torso_sq += pitch * pitch
            cog_sum += math.hypot(e[2], e[3])
            if self._summary is not None:
                self._summary.add(walker, e)
            if self._decision_over(landed0, in_arc0):
                break
        energy = walker.mechanical_work_j - work0
        ep["energy_j"] += energy
        unstable = fallen and sim.fall_reason == "simulation unstable"
        if unstable:  # keep everything finite: the state is garbage, do not read it further
            plant.reset()
        if fallen:  # the state where the fall was seen
            e = walker.tracking_errors()
            pitch = plant.torso_pitch_rad()
            torso_sq, cog_m = pitch * pitch, math.hypot(e[2], e[3])
        else:  # the means over the decision's periods (one period: its end state)
            torso_sq, cog_m = torso_sq / chunks, cog_sum / chunks
        steps = len(walker.records)
        done = not fallen and steps >= self.course_steps
        stalled = not fallen and not done and plant.data.time >= ep["time_limit_s"]
        terms = reward_terms(self.reward_weights,
                             advance_m=(plant.hip_x_m() - hip_x) * (not unstable),
                             fallen=fallen, torso_sq=torso_sq, cog_m=cog_m, energy_j=energy,
                             action_change_sq=float(np.sum((a - a_prev) ** 2)), done=done,
                             stalled=stalled)
        reward = float(sum(terms.values()))
        terminated = fallen or (done and self.terminate_on_success)
        truncated = not terminated and (done or stalled)
        obs = self._observation()
        info = self._info(terms)
        info["sim_unstable"] = unstable
        info["is_success"] = done  # SB3's success rate
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, truncated, info

    # --- observation and info ------------------------------------------------------------------
    def _observation(self) -> np.ndarray:
        return observation.write(self._obs, self.sim, self._action, self.controller_obs,
                                 self._summary, self.course_steps)

    def _info(self, terms: dict) -> dict:
        sim, ep = self.sim, self._episode
        p, w = sim.plant, sim.walker
        sup_x = p.sole_point("LR"[w.support])[0]
        info = {
            "slope_estimate_deg": w.slope_estimate_deg,
            "true_slope_deg": p.terrain.angle_deg(sup_x),
            "fallen": sim.fallen,
            "fall_reason": sim.fall_reason,
            "distance_m": p.hip_x_m() - ep["hip_x0"],
            "steps_completed": len(w.records),
            "time_s": p.time,
            "gains": dict(zip(GAIN_NAMES, map(float, self._gains), strict=True)),
            "energy_j": ep["energy_j"],
            "actions_clipped": ep["clipped"],
            "terrain": list(ep["terrain"].segments),
            "conditions": dict(ep["conditions"]),
            "phase": Phase(w.phase).name.lower(),
            "sim_unstable": False,
        }
        for name, v in terms.items():
            info[f"reward_{name}"] = float(v)
        return info

    # --- rendering ------------------------------------------------------------------------------
    def render(self):
        if self._pictures is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode to make()")
            return None
        return self._pictures.render(self.sim.plant)

    def close(self) -> None:
        if self._pictures is not None:
            self._pictures.close()


# the docstring's generated tables: one copy of each, their declarations
BipedSlopeEnv.__doc__ = (BipedSlopeEnv.__doc__
                         .replace("{CONDITIONS_TABLE}", conditions_table())
                         .replace("{OBSERVATION_TABLE}",
                                  observation.field_table("OBSERVATION_FIELDS", "    ")))
