"""``BipedSlope-v0``: the paper's walking controller with its gains as actions.

The env only composes: terrain and robot model -> plant (MuJoCo) -> sensors -> controller ->
torques -> plant (``run.Simulation``), and adds actions, observations and rewards.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .controller.walker import Phase, Walker
from .params import DEFAULT_PARAMS, TUNABLE_GAINS, Params
from .run import Simulation
from .terrain import MAX_ANGLE_DEG, TRAIN_ANGLE_DEG, Terrain, sample_terrain
from .terrain import slope_set as _slope_set

__all__ = ["BipedSlopeEnv", "GAIN_NAMES", "OBSERVATION_STRUCTURE", "observation_field",
           "CONTROLLER_OBSERVATION_STRUCTURE", "OBS_SIZE", "CONTROLLER_OBS_SIZE", "REWARD_TERMS",
           "CONDITIONS", "check_condition"]

# the action's entries: residuals on these gains (params.TUNABLE_GAINS, fields of Gains)
GAIN_NAMES = TUNABLE_GAINS


def _layout(fields: tuple[tuple[str, int], ...], start: int = 0) -> dict[str, tuple[int, int]]:
    """name -> (first index, length) of fields laid end to end from ``start``."""
    out, i = {}, start
    for name, n in fields:
        out[name] = (i, n)
        i += n
    return out


# the observation, in order: (name, length); the layout below is derived from it, and
# _observation writes each field by name
OBSERVATION_FIELDS = (
    ("joint_angles_rad", 6),  # encoders, physical order L hip, knee, ankle, R hip, knee, ankle
    ("joint_velocities_rad_s", 6),
    ("touch", 4),  # 1.0 when on: L toe, L heel, R toe, R heel
    ("support_leg", 1),  # 0 left, 1 right
    ("phase", 4),  # one-hot: settle, swing, arc (toe/heel contact), double support
    ("swing_clock", 1),  # time into the swing / T
    ("slope_estimate_rad", 1),  # the controller's estimate of the support plane
    ("tip_error_m", 2),  # swing-tip reference - response (x, y), controller's frame
    ("cog_error_m", 2),  # COG target - response (x, y)
    ("torso_error_rad", 1),  # θ3^d - θ3
    ("foot_error_rad", 1),  # θ6^d - θ6
    ("gains_log_ratio", len(GAIN_NAMES)),  # log_r(gain / hand-tuned) in force (= last action)
)
# name -> (first index, length): the observation layout
OBSERVATION_STRUCTURE = _layout(OBSERVATION_FIELDS)
OBS_SIZE = sum(n for _, n in OBSERVATION_FIELDS)
# with controller_obs=True: what the controller itself knows beyond that, appended
CONTROLLER_OBSERVATION_FIELDS = (
    ("step_period_s", 1),  # the controller's own gait period T [s]
    ("dob_disturbance", 6),  # the DOB's disturbance estimates / torque limits
)
CONTROLLER_OBSERVATION_STRUCTURE = _layout(CONTROLLER_OBSERVATION_FIELDS, OBS_SIZE)
CONTROLLER_OBS_SIZE = OBS_SIZE + sum(n for _, n in CONTROLLER_OBSERVATION_FIELDS)
# with step_obs=True (needs controller_obs): what the controller learned over its last step
STEP_OBSERVATION_FIELDS = (
    ("last_contact", 3),  # one-hot: how the last landing first touched (flat, toe, heel)
    ("last_arc_blocked", 1),  # 1.0 if its arc was blocked (a straddled ridge)
    ("last_replaced", 1),  # 1.0 if the foot was lifted and re-placed
    ("estimate_change_rad", 1),  # the slope estimate's change at the last landing
    ("step_torso_rms_rad", 1),  # RMS of the torso angle error over the last step
    ("step_cog_rms_m", 1),  # RMS of the COG error (x and y) over the last step
    ("step_dob_mean", 6),  # the DOB's estimates / torque limits, averaged over the last step
    ("course_progress", 1),  # steps landed / course steps
)
STEP_OBSERVATION_STRUCTURE = _layout(STEP_OBSERVATION_FIELDS, CONTROLLER_OBS_SIZE)
STEP_OBS_SIZE = CONTROLLER_OBS_SIZE + sum(n for _, n in STEP_OBSERVATION_FIELDS)
_OBS_SLICES = {name: slice(i, i + n) for name, (i, n) in
               (OBSERVATION_STRUCTURE | CONTROLLER_OBSERVATION_STRUCTURE
                | STEP_OBSERVATION_STRUCTURE).items()}
# a decision every decision_period_s; one per gait step (at each landing); or at each landing
# and, on an early contact, at the start of the arc (issue 15's "optionally also at the start of
# the arc": the first decision period after the walker enters its arc phase)
DECISIONS = ("period", "step", "arc")


def observation_field(obs: np.ndarray, name: str) -> np.ndarray:
    """One named field of an observation (``OBSERVATION_STRUCTURE`` and the controller's)."""
    return obs[..., _OBS_SLICES[name]]

REWARD_TERMS = ("progress", "alive", "torso", "cog", "energy", "action_rate", "fall", "success",
                "stall")
DEFAULT_REWARD_WEIGHTS = {
    "progress": 100.0,  # per metre the hip advances along x
    "alive": 0.05,  # per decision period not fallen
    "torso": 2.0,  # × (true torso pitch [rad])², per decision
    "cog": 0.02,  # × |COG error| / 1 cm, per decision (the controller's own error; linear so
    #              that a large error on a steep slope does not swamp every other term)
    "energy": 0.01,  # per joule of positive and negative mechanical work Σ|τ q̇| dt
    "action_rate": 0.05,  # × |a - a_prev|²
    "fall": 20.0,  # once, on a fall
    "success": 0.0,  # once, when the course is completed
    "stall": 0.0,  # once, when the time limit ends the episode (a stall is a failure too)
}

# task conditions: name -> (allowed low, allowed high, the paper's default)
CONDITIONS = {
    "step_period_s": (0.8, 5.0, 3.0),
    "payload_kg": (0.0, 10.0, 0.0),
    "payload_add_kg": (0.0, 10.0, 0.0),  # added to the plant's payload mid-course ...
    "payload_add_step": (0.0, 100.0, 0.0),  # ... once this many steps have landed (0: never)
    "friction": (0.2, 2.0, 1.0),
    "patch_friction": (0.0, 2.0, 0.0),  # a stretch of ground with this friction (0: none) ...
    "patch_start_m": (0.0, 30.0, 0.0),  # ... from here (>= terrain.MIN_START_M) ...
    "patch_length_m": (0.0, 5.0, 0.0),  # ... this long, horizontally (0: none)
    "model_mass_scale": (0.5, 1.5, 1.0),
    "encoder_noise_rad": (0.0, 0.01, 0.0),
    "touch_noise_n": (0.0, 20.0, 0.0),
    "dob_inertia_scale": (0.25, 2.0, 1.0),
}


def _condition(name: str, value) -> tuple[float, float]:
    return _range(name, value, *CONDITIONS[name][:2])


def check_condition(name: str, value) -> float:
    """A task condition fixed to one number, checked as ``make`` checks it (``ValueError``)."""
    if name not in CONDITIONS:
        raise ValueError(f"unknown condition {name!r}: one of {', '.join(CONDITIONS)}")
    return _condition(name, value)[0]


def _range(name: str, value, lo: float, hi: float) -> tuple[float, float]:
    """A number or a (low, high) range within [lo, hi], as a pair."""
    if isinstance(value, (int, float)):
        pair = (float(value), float(value))
    else:
        try:
            pair = tuple(float(v) for v in value)
        except (TypeError, ValueError):
            pair = ()
        if len(pair) != 2 or pair[0] > pair[1]:
            raise ValueError(f"{name} = {value!r}: give a number or a (low, high) range")
    if not all(math.isfinite(v) and lo <= v <= hi for v in pair):
        raise ValueError(f"{name} = {value!r}: must lie within [{lo}, {hi}]")
    return pair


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
    ``Box(-inf, inf, (35,), float32)``: only what the robot knows (encoders, touch sensors, its
    gait state, its own estimate and tracking errors, the gains in force); never the true slope
    or the simulator's world state. Layout in ``OBSERVATION_STRUCTURE``:

    | indices | what | unit |
    |---|---|---|
    | 0-5 | joint angles (L hip, knee, ankle, R hip, knee, ankle) | rad |
    | 6-11 | joint velocities | rad/s |
    | 12-15 | touch sensors on (L toe, L heel, R toe, R heel) | 0/1 |
    | 16 | support leg (0 left, 1 right) | |
    | 17-20 | phase one-hot (settle, swing, arc, double support) | |
    | 21 | swing clock, time into the swing / T | |
    | 22 | slope estimate of the support plane | rad |
    | 23-24 | swing-tip error, reference - response (x, y) | m |
    | 25-26 | COG error, target - response (x, y) | m |
    | 27 | torso angle error θ3^d - θ3 | rad |
    | 28 | swing-foot angle error θ6^d - θ6 | rad |
    | 29-34 | gains in force, log_r(gain / hand-tuned) | |

    With ``controller_obs=True`` (``Box(-inf, inf, (42,))``), two things the controller itself
    knows are appended (``CONTROLLER_OBSERVATION_STRUCTURE``): its gait period T [s] (35), and
    its six disturbance observers' estimates τ̂ over the torque limits (36-41, physical order),
    which carry the load of a payload or a slope.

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

    ``reset(options={"terrain": [(x_start_m, angle_deg), ...]})`` fixes one episode's ground.

    ## Episode end
    *Terminated* on a fall: the hip closer than 0.22 m to the ground beneath it, the torso
    tilted beyond 45°, a body other than a sole touching the ground, or the simulation going
    unstable (non-finite state or MuJoCo's bad-acceleration warning; ``info["sim_unstable"]``).
    *Truncated* at the end of the course (``course_steps`` steps landed, default 10) or after
    ``time_limit_s`` (default: enough for the course at the episode's step period). This is the
    one time limit: the registration adds no ``TimeLimit`` wrapper, so a longer course or a
    slower gait gets the time it needs.

    ## Arguments
    ``gymnasium.make("BipedSlope-v0", **kwargs)``:

    | argument | default | meaning |
    |---|---|---|
    | slope_set | "train" | a named terrain set, or "train" (the random distribution) |
    | train_angle_deg | (-15, 15) | angles [deg] of the random terrains ("train", "val"), or one |
    | decision_period_s | 0.1 | how long each action's gains are held |
    | gain_ratio | 4.0 | r in gain = hand-tuned × r^a |
    | course_steps | 10 | steps that complete the course |
    | time_limit_s | None | truncation time (None: derived from the step period) |
    | step_period_s | 3.0 | T; a number or a (low, high) range sampled per episode |
    | payload_kg | 0.0 | torso payload (plant only); number or range |
    | payload_add_kg | 0.0 | payload added mid-course, in the plant (a load picked up) |
    | payload_add_step | 0 | ... once this many steps have landed (0: never); rounded |
    | friction | 1.0 | ground friction; number or range |
    | patch_friction | 0.0 | friction of a stretch of ground (0: no patch), in the plant |
    | patch_start_m, patch_length_m | 0.0 | where the patch begins (x >= 0.17 m), how long |
    | model_mass_scale | 1.0 | controller's link masses / plant's; number or range |
    | encoder_noise_rad | 0.0 | encoder noise std; number or range |
    | touch_noise_n | 0.0 | touch-force noise std [N]; number or range |
    | dob_inertia_scale | 1.0 | DOB nominal inertia mismatch; number or range |
    | reward_weights | None | overrides of ``DEFAULT_REWARD_WEIGHTS`` |
    | controller_obs | False | append T and the DOB's estimates to the observation |
    | step_obs | False | also append what the last step taught (``STEP_OBSERVATION_FIELDS``) |
    | decision | "period" | "period", "step" (at each landing) or "arc" (also at an arc's start) |
    | terminate_on_success | False | a completed course is terminated, not truncated |
    | render_mode | None | "rgb_array" or "human" |
    | width, height | 640, 360 | rendered frame size |

    ## Version history
    - v0: first release (``controller_obs``, ``train_angle_deg``, the step decisions and
      observations, the mid-course payload and the friction patch added later; their defaults
      leave the observation layout, the distribution and the physics as they were: torque
      traces bit-identical).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}  # per instance: below

    def __init__(self, slope_set: str = "train", train_angle_deg=TRAIN_ANGLE_DEG,
                 decision_period_s: float = 0.1,
                 gain_ratio: float = 4.0, course_steps: int = 10,
                 time_limit_s: float | None = None, step_period_s=3.0, payload_kg=0.0,
                 friction=1.0, model_mass_scale=1.0, encoder_noise_rad=0.0, touch_noise_n=0.0,
                 dob_inertia_scale=1.0, payload_add_kg=0.0, payload_add_step=0,
                 patch_friction=0.0, patch_start_m=0.0, patch_length_m=0.0,
                 reward_weights: dict | None = None,
                 controller_obs: bool = False, step_obs: bool = False,
                 decision: str = "period", terminate_on_success: bool = False,
                 render_mode: str | None = None,
                 width: int = 640, height: int = 360,
                 params: Params = DEFAULT_PARAMS, **unknown) -> None:
        super().__init__()
        if unknown:
            import inspect

            allowed = [p for p in inspect.signature(type(self).__init__).parameters
                       if p not in ("self", "unknown")]
            raise ValueError(f"BipedSlope-v0 got unknown argument(s) {sorted(unknown)}; "
                             f"allowed: {', '.join(allowed)}")
        if not isinstance(params, Params):
            raise ValueError("params must be a biped_slope_env.params.Params")
        self.params = params
        dt = params.sim.dt_s
        if not (isinstance(decision_period_s, (int, float)) and dt <= decision_period_s <= 5.0):
            raise ValueError(f"decision_period_s = {decision_period_s!r}: must be in [{dt}, 5] s")
        self.n_ticks = max(1, int(round(decision_period_s / dt)))
        self.decision_period_s = self.n_ticks * dt
        # one frame per decision: a video plays in real time
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / self.decision_period_s}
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
        self.train_angle_deg = _range("train_angle_deg", train_angle_deg, -MAX_ANGLE_DEG,
                                      MAX_ANGLE_DEG)
        self.slope_set_name = slope_set
        # "val" (model selection) follows the training range; "test" stays the benchmark's
        angles = self.train_angle_deg if slope_set == "val" else TRAIN_ANGLE_DEG
        self._terrains = None if slope_set == "train" else _slope_set(slope_set, angle_deg=angles)
        self.conditions = {
            "step_period_s": _condition("step_period_s", step_period_s),
            "payload_kg": _condition("payload_kg", payload_kg),
            "friction": _condition("friction", friction),
            "model_mass_scale": _condition("model_mass_scale", model_mass_scale),
            "encoder_noise_rad": _condition("encoder_noise_rad", encoder_noise_rad),
            "touch_noise_n": _condition("touch_noise_n", touch_noise_n),
            "dob_inertia_scale": _condition("dob_inertia_scale", dob_inertia_scale),
            "payload_add_kg": _condition("payload_add_kg", payload_add_kg),
            "payload_add_step": _condition("payload_add_step", payload_add_step),
            "patch_friction": _condition("patch_friction", patch_friction),
            "patch_start_m": _condition("patch_start_m", patch_start_m),
            "patch_length_m": _condition("patch_length_m", patch_length_m),
        }
        self.reward_weights = dict(DEFAULT_REWARD_WEIGHTS)
        for k, v in (reward_weights or {}).items():
            if k not in DEFAULT_REWARD_WEIGHTS:
                raise ValueError(f"reward_weights: unknown term {k!r}; terms are {REWARD_TERMS}")
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ValueError(f"reward_weights[{k!r}] = {v!r}: must be a finite number")
            self.reward_weights[k] = float(v)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: one of "
                             f"{self.metadata['render_modes']} or None")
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
        n_obs = STEP_OBS_SIZE if step_obs else CONTROLLER_OBS_SIZE if controller_obs else OBS_SIZE
        self.action_space = spaces.Box(-1.0, 1.0, (6,), np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)
        self._hand = np.array([getattr(params.gains, n) for n in GAIN_NAMES])
        self.sim = Simulation(params)
        self._renderer = None
        self._viewer = None
        self._episode: dict[str, Any] = {}
        self._action = np.zeros(6)
        self._obs = np.zeros(n_obs, dtype=np.float32)

    # --- episode set-up -------------------------------------------------------------------
    def _draw(self, name: str) -> float:
        lo, hi = self.conditions[name]
        return lo if lo == hi else float(self.np_random.uniform(lo, hi))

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
        terrain = self._pick_terrain(options)
        cond = {name: self._draw(name) for name in self.conditions}
        for name, value in ((options or {}).get("conditions") or {}).items():
            cond[name] = check_condition(name, value)  # this episode's, fixed by the caller
        cond["payload_add_step"] = float(round(cond["payload_add_step"]))
        params = replace(self.params, gait=replace(self.params.gait, T_s=cond["step_period_s"]))
        sim = self.sim
        sim.params = params
        sim.walker = Walker(params, model_mass_scale=cond["model_mass_scale"],
                            dob_inertia_scale=cond["dob_inertia_scale"])
        sim.plant.set_payload(cond["payload_kg"])
        patch = None
        if cond["patch_friction"] > 0 and cond["patch_length_m"] > 0:
            x0 = cond["patch_start_m"]
            patch = (x0, x0 + cond["patch_length_m"], cond["patch_friction"])
        sim.plant.set_friction(cond["friction"], patch)
        sim.set_sensor_noise(np.random.default_rng(self.np_random.integers(2**63)),
                             cond["encoder_noise_rad"], cond["touch_noise_n"])
        sim.reset(terrain)
        g = params.gait
        limit = self.time_limit_s or g.course_time_limit_s(self.course_steps)
        self._action[:] = 0.0
        self._episode = dict(terrain=terrain, conditions=cond, time_limit_s=limit,
                             hip_x0=sim.plant.hip_x_m(), energy_j=0.0, clipped=0,
                             steps=0, payload_added=False)
        self._step_acc = np.zeros(9)  # over the current step: n, Σ torso², Σ |COG|², Σ dob (6)
        self._last_step = np.zeros(9)  # the same, over the last completed step
        self._alpha_prev = self._alpha_change = 0.0
        self._apply_gains(self._action)
        return self._observation(), self._info({t: 0.0 for t in REWARD_TERMS})

    # --- the step ---------------------------------------------------------------------------
    def _check_action(self, action) -> np.ndarray:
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
        w = self.sim.walker
        w.set_gains(replace(w.params.gains, **dict(zip(GAIN_NAMES, k, strict=True))))
        self._gains = k

    def step(self, action):
        if not self._episode:
            raise RuntimeError("call reset() before step()")
        a = self._check_action(action)
        a_prev = self._action.copy()
        self._action[:] = a
        self._apply_gains(a)
        sim, ep = self.sim, self._episode
        plant = sim.plant
        hip_x = plant.hip_x_m()
        work0 = sim.walker.dob.work
        landed0 = len(sim.walker.records)
        in_arc0 = sim.walker.phase == Phase.ARC
        chunks, torso_sq, cog_sum = 0, 0.0, 0.0
        while True:  # one decision period, or (decision="step"/"arc") until the next event
            fallen = sim.run(self.n_ticks)
            self._payload_change()
            if fallen:
                break
            chunks += 1
            e = sim.walker.tracking_errors()
            pitch = plant.torso_pitch_rad()
            torso_sq += pitch * pitch
            cog_sum += math.hypot(e[2], e[3])
            if self.step_obs:
                self._accumulate_step(e)
            if (self.decision == "period" or len(sim.walker.records) > landed0
                    or plant.data.time >= ep["time_limit_s"]
                    or (self.decision == "arc" and not in_arc0
                        and sim.walker.phase == Phase.ARC)):
                break
        energy = sim.walker.dob.work - work0
        ep["energy_j"] += energy
        unstable = fallen and sim.fall_reason == "simulation unstable"
        if unstable:  # keep everything finite: the state is garbage, do not read it further
            plant.reset()
        w = self.reward_weights
        if fallen:  # the state where the fall was seen
            ex, ey = self._cog_err()
            pitch = plant.torso_pitch_rad()
            torso_sq, cog_m = pitch * pitch, math.hypot(ex, ey)
        else:  # the means over the decision's periods (one period: its end state)
            torso_sq, cog_m = torso_sq / chunks, cog_sum / chunks
        steps = len(sim.walker.records)
        done = not fallen and steps >= self.course_steps
        stalled = not fallen and not done and plant.data.time >= ep["time_limit_s"]
        terms = {
            "progress": w["progress"] * (plant.hip_x_m() - hip_x) * (not unstable),
            "alive": w["alive"] * (not fallen),
            "torso": -w["torso"] * torso_sq,
            "cog": -w["cog"] * cog_m / 0.01,
            "energy": -w["energy"] * energy,
            "action_rate": -w["action_rate"] * float(np.sum((a - a_prev) ** 2)),
            "fall": -w["fall"] * fallen,
            "success": w["success"] * done,
            "stall": -w["stall"] * stalled,
        }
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

    def _accumulate_step(self, e) -> None:
        """Sums over the current step for ``step_obs`` (``e``: the walker's tracking errors
        now); at a landing they become the last step's, and the estimate's change is kept."""
        w = self.sim.walker
        acc = self._step_acc
        acc[0] += 1.0
        acc[1] += e[4] * e[4]
        acc[2] += e[2] * e[2] + e[3] * e[3]
        acc[3:9] += w.dob.tau_hat / w.dob.limits
        if len(w.records) > self._episode["steps"]:
            self._episode["steps"] = len(w.records)
            self._last_step[:] = acc
            acc[:] = 0.0
            self._alpha_change = w.alpha - self._alpha_prev
            self._alpha_prev = w.alpha

    def _payload_change(self) -> None:
        """A load picked up mid-course: the plant's payload grows (the controller is not told)."""
        ep, cond = self._episode, self._episode["conditions"]
        at = cond["payload_add_step"]
        if (not ep["payload_added"] and cond["payload_add_kg"] > 0 and at >= 1
                and len(self.sim.walker.records) >= at):
            self.sim.plant.set_payload(cond["payload_kg"] + cond["payload_add_kg"])
            ep["payload_added"] = True

    # --- observation and info ------------------------------------------------------------------
    def _cog_err(self) -> tuple[float, float]:
        e = self.sim.walker.tracking_errors()
        return e[2], e[3]

    def _observation(self) -> np.ndarray:
        sim = self.sim
        w, p = sim.walker, sim.plant
        o, f = self._obs, _OBS_SLICES
        q, qd, touch = (p.q, p.qd, p.touch) if sim._rng is None else (
            sim._q_noisy, sim._qd_noisy, sim._touch_noisy)
        o[f["joint_angles_rad"]] = q
        o[f["joint_velocities_rad_s"]] = qd
        o[f["touch"]] = touch > w.touch_threshold
        o[f["support_leg"]] = w.support
        phase = o[f["phase"]]
        phase[:] = 0.0
        phase[int(w.phase)] = 1.0
        o[f["swing_clock"]] = w.swing_clock
        o[f["slope_estimate_rad"]] = w.alpha
        e = w.tracking_errors()
        o[f["tip_error_m"]] = e[0:2]
        o[f["cog_error_m"]] = e[2:4]
        o[f["torso_error_rad"]] = e[4]
        o[f["foot_error_rad"]] = e[5]
        o[f["gains_log_ratio"]] = self._action
        if self.controller_obs:
            o[f["step_period_s"]] = w.params.gait.T_s
            o[f["dob_disturbance"]] = w.dob.tau_hat / w.dob.limits
        if self.step_obs:
            last, n = self._last_step, max(self._last_step[0], 1.0)
            rec = w.records[-1] if w.records else None
            contact = o[f["last_contact"]]
            contact[:] = 0.0
            if rec is not None:
                contact[("flat", "toe", "heel").index(rec.first_contact)] = 1.0
            o[f["last_arc_blocked"]] = float(rec.arc_blocked) if rec else 0.0
            o[f["last_replaced"]] = float(rec.replaced) if rec else 0.0
            o[f["estimate_change_rad"]] = self._alpha_change
            o[f["step_torso_rms_rad"]] = math.sqrt(last[1] / n)
            o[f["step_cog_rms_m"]] = math.sqrt(last[2] / n)
            o[f["step_dob_mean"]] = last[3:9] / n
            o[f["course_progress"]] = len(w.records) / self.course_steps
        if not np.all(np.isfinite(o)):
            np.nan_to_num(o, copy=False, nan=0.0, posinf=0.0, neginf=0.0)
        return o.copy()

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
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode to make()")
            return None
        import mujoco

        p = self.sim.plant
        if self.render_mode == "human":
            if self._viewer is None:
                import os

                import mujoco.viewer

                if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
                    raise RuntimeError("render_mode='human' needs a display; headless, use "
                                       "render_mode='rgb_array' with MUJOCO_GL=egl")

                self._viewer = mujoco.viewer.launch_passive(p.model, p.data)
            self._follow(self._viewer.cam)
            self._viewer.sync()
            return None
        if self._renderer is None:
            self._renderer = _offscreen_renderer(p.model, self.height, self.width)
            self._cam = mujoco.MjvCamera()
            self._cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._follow(self._cam)
        self._renderer.update_scene(p.data, self._cam)
        return self._renderer.render()

    def _follow(self, cam) -> None:
        """A side camera that follows the hip, the slope ahead in view."""
        qp = self.sim.plant.data.qpos
        cam.lookat[:] = (qp[0] + 0.25, 0.0, self.sim.plant.terrain.height(qp[0] + 0.25) + 0.2)
        cam.distance = 1.6
        cam.azimuth = 90.0
        cam.elevation = -8.0

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None


def _offscreen_renderer(model, height: int, width: int):
    """``mujoco.Renderer``, or a RuntimeError that says what to set when there is no OpenGL."""
    import os
    import warnings

    import mujoco

    try:
        with warnings.catch_warnings():  # GLFW's own warnings say the same, less usefully
            warnings.simplefilter("ignore")
            return mujoco.Renderer(model, height, width)
    except mujoco.FatalError as e:
        gl = os.environ.get("MUJOCO_GL")
        raise RuntimeError(
            f"render_mode='rgb_array' could not create an OpenGL context (MUJOCO_GL="
            f"{gl if gl else 'unset'}): on a machine without a display, set MUJOCO_GL=egl "
            f"(or MUJOCO_GL=osmesa) before Python starts; MuJoCo said: {e}") from None
