"""Run the standalone controller on the plant: the loop terrain -> plant -> sensors -> controller.

``run_episode`` is the one place that couples them outside the env; the env, the paper
reproduction, the tests and the benchmarks all use it (or ``Simulation``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import fastloop
from .controller.walker import Phase, Walker
from .fastloop import FastLoop
from .params import DEFAULT_PARAMS, Params
from .plant import Plant
from .terrain import Terrain

__all__ = ["Simulation", "EpisodeLog", "StepTruth", "LandingTracker", "run_episode",
           "support_roll_deg",
           "FALL_HIP_HEIGHT_M",
           "FALL_TILT_RAD", "STICK_POINTS", "step_truth", "stick_points"]

# world points drawn as the stick figure: (body or site name, kind)
STICK_POINTS = (("L_toe_pt", "site"), ("L_heel_pt", "site"), ("L_sole_pt", "site"),
                ("L_foot", "body"), ("L_shank", "body"), ("torso", "body"), ("torso_top", "body"),
                ("R_shank", "body"), ("R_foot", "body"), ("R_sole_pt", "site"),
                ("R_heel_pt", "site"), ("R_toe_pt", "site"))

VEL_WINDOW_S = 0.01  # encoder velocities are differences over this window (sets their noise)
FALL_HIP_HEIGHT_M = 0.22  # hip closer than this to the ground below it: fallen
FALL_TILT_RAD = math.radians(45.0)  # torso tilted further than this: fallen


@dataclass
class StepTruth:
    """Ground truth at one landing (scoring only): where the feet are and what is under them."""

    step: int
    estimate_deg: float  # the controller's estimate for the landed foot's plane
    true_deg: float  # the true inclination under the landed foot (its sole centre)
    both_on_slope: bool  # both feet wholly on one segment of the same (non-flat) angle
    landed_x_m: float
    support_x_m: float
    support_slip_m: float  # how far the support sole point moved during that step

    @property
    def error_deg(self) -> float:
        return self.estimate_deg - self.true_deg


@dataclass
class EpisodeLog:
    """Per-tick traces (recorded every ``every`` ticks) and the outcome of one run."""

    t: list = field(default_factory=list)
    q: list = field(default_factory=list)
    tau: list = field(default_factory=list)
    hip: list = field(default_factory=list)  # world (x, z) [m], ground truth
    soles: list = field(default_factory=list)  # world (xL, zL, xR, zR) [m], ground truth
    cog: list = field(default_factory=list)  # controller's COG in its frame [m]
    cog_target: list = field(default_factory=list)
    tip: list = field(default_factory=list)  # controller's swing tip in its frame [m]
    tip_ref: list = field(default_factory=list)
    torso_deg: list = field(default_factory=list)  # controller's θ3 - 90° [deg]
    phase: list = field(default_factory=list)
    support: list = field(default_factory=list)
    estimate_deg: list = field(default_factory=list)
    true_support_deg: list = field(default_factory=list)  # ground truth under the support foot
    sticks: list = field(default_factory=list)  # world (x, z) of STICK_POINTS, ground truth
    truth: list = field(default_factory=list)  # StepTruth per landing
    max_abs_tau: np.ndarray = field(default_factory=lambda: np.zeros(6))
    saturated_ticks: int = 0
    # the support foot's largest roll in single support relative to the ground under it: the
    # smaller of its angles to the plane under its heel and the plane under its toe (a foot lying
    # on either plane rolls 0; one pivoting on a ridge rolls by its angle to both) [deg]
    max_support_roll_deg: float = 0.0
    ticks: int = 0
    fallen: bool = False
    fall_reason: str = ""
    steps: int = 0


class Simulation:
    """A plant and a walker stepping together, with ground-truth fall detection."""

    def __init__(self, params: Params = DEFAULT_PARAMS, terrain: Terrain | None = None,
                 payload_kg: float = 0.0, plant: Plant | None = None,
                 walker: Walker | None = None) -> None:
        self.params = params
        self.plant = plant or Plant(params, terrain, payload_kg=payload_kg)
        if terrain is not None and plant is not None:
            self.plant.set_terrain(terrain)
        self.walker = walker or Walker(params)
        self.set_sensor_noise(None)
        self._fast = self._fast_loop()
        self._tau_log = None
        self.ticks = 0  # control ticks run since the simulation was made
        self.reset()

    def reset(self, terrain: Terrain | None = None) -> None:
        if terrain is not None:
            self.plant.set_terrain(terrain)
        self.plant.reset()
        self.time = 0.0  # the robot's clock; advanced as MuJoCo advances data.time (bit-equal)
        self._dt = self.plant.model.opt.timestep
        self.walker.reset(self.plant.q, self.plant.qd, support=1)
        self.fallen = False
        self.fall_reason = ""

    def set_sensor_noise(self, rng: np.random.Generator | None, encoder_rad: float = 0.0,
                         touch_n: float = 0.0) -> None:
        """Gaussian noise on the encoders [rad] (and their velocities) and touch forces [N]."""
        self._rng = rng if (encoder_rad > 0 or touch_n > 0) else None
        self._enc_noise, self._touch_noise = encoder_rad, touch_n
        self._q_noisy, self._qd_noisy, self._touch_noisy = np.zeros(6), np.zeros(6), np.zeros(4)

    def tick(self) -> np.ndarray:
        """One control tick: sensors -> controller -> torques -> one physics step."""
        p = self.plant
        t = self.time
        # the controller writes its torques straight into the motors' inputs
        if self._rng is None:
            tau = self.walker.step(t, p.q, p.qd, p.touch, p.ctrl)
        else:
            tau = self.walker.step(t, *self._noisy_sensors(), p.ctrl)
        p.advance()
        self.time = t + self._dt  # what mj_step did to data.time (reading it costs ~1 µs)
        self.ticks += 1
        return tau

    def run(self, n_ticks: int, check_every: int = 20) -> bool:
        """Run up to ``n_ticks`` ticks, checking for a fall every ``check_every`` and at the end.

        Returns True if the robot fell (the run stops at the check that saw it). With exact
        sensors the ticks between checks run in compiled code (``fastloop``: the same torques
        as ``tick``, to the last bit); a MuJoCo error raises ``fastloop.SimulationError``.
        ``record_torques()`` keeps every tick's torques.
        """
        if self._rng is None and self._fast is not None:
            if self._fast.plant is not self.plant:  # a plant swapped in: bind the loop to it
                self._fast = self._fast_loop()
            return self._run_fast(n_ticks, check_every)
        tick, check = self.tick, self.check_fall
        log = self._tau_log
        for i in range(1, n_ticks + 1):
            tau = tick()
            if log is not None:
                log.append(tau.copy())
            if (i % check_every == 0 or i == n_ticks) and check():
                return True
        return False

    def _run_fast(self, n_ticks: int, check_every: int) -> bool:
        fast, walker, log = self._fast, self.walker, self._tau_log
        buf = None if log is None else np.empty((n_ticks, 6))
        done = 0
        while done < n_ticks:  # a landing ends a call early: its record, then on
            k, self.time, landed, reason = fast.run(walker, self.time, done, n_ticks,
                                                    check_every, buf)
            if log is not None:
                log.extend(row.copy() for row in buf[:k])
            done += k
            self.ticks += k
            if landed:
                walker.record_landing()
            if reason:
                self.fallen, self.fall_reason = True, reason
                return True
        return False

    # --- copies: everything but the compiled loop, which is bound anew to the copied plant ----
    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "_fast"}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._fast = self._fast_loop()

    def record_torques(self, on: bool = True) -> list | None:
        """From now on keep every tick's torques (physical order) in the list returned."""
        self._tau_log = [] if on else None
        return self._tau_log

    def _fast_loop(self) -> FastLoop | None:
        if not fastloop.available():
            _slow_path_notice()
            return None
        return FastLoop(self.plant, FALL_HIP_HEIGHT_M, FALL_TILT_RAD)

    def sensor_readings(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Encoders, joint velocities and touch forces as the controller last read them."""
        if self._rng is None:
            p = self.plant
            return p.q, p.qd, p.touch
        return self._q_noisy, self._qd_noisy, self._touch_noisy

    def _noisy_sensors(self):
        p, rng = self.plant, self._rng
        e = self._enc_noise
        # angle noise, and the velocity as a difference of two readings VEL_WINDOW_S apart sees it
        np.add(p.q, rng.normal(0.0, e, 6), out=self._q_noisy)
        np.add(p.qd, rng.normal(0.0, e * 2**0.5 / VEL_WINDOW_S, 6), out=self._qd_noisy)
        np.add(p.touch, rng.normal(0.0, self._touch_noise, 4), out=self._touch_noisy)
        return self._q_noisy, self._qd_noisy, self._touch_noisy

    def check_fall(self) -> bool:
        """Ground truth: hip height above the ground below it, torso tilt, body contact."""
        p = self.plant
        hx, hz, pitch = p.hip_x_m(), p.hip_z_m(), p.torso_pitch_rad()
        reason = ""
        if p.is_unstable():
            reason = "simulation unstable"
        elif hz - p.terrain.height(hx) < FALL_HIP_HEIGHT_M:
            reason = "hip too low"
        elif abs(pitch) > FALL_TILT_RAD:
            reason = "torso tilted"
        elif p.non_foot_ground_contact():
            reason = "body touched the ground"
        if reason:
            self.fallen, self.fall_reason = True, reason
        return self.fallen


_SLOW_PATH_NOTE = ("biped-slope-env: the compiled loop (biped_slope_env._fastloop) is not in use: "
                   "{why}; the env steps tick by tick, about 12% slower (docs/performance.md)")
_noticed_slow_path = False


def _slow_path_notice() -> None:
    """Say once per process, on stderr, that the compiled loop is not in use, and why."""
    global _noticed_slow_path
    if not _noticed_slow_path:
        import sys

        print(_SLOW_PATH_NOTE.format(why=fastloop.unavailable_reason or "it is not built"),
              file=sys.stderr)
        _noticed_slow_path = True


class LandingTracker:
    """Ground truth at each landing of ``sim``'s walker, as the landings happen (scoring only).

    Call ``update()`` after every tick (or decision); ``truths`` holds one ``StepTruth`` per
    landing, with the support foot's slip measured since the previous landing.
    """

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self.truths: list[StepTruth] = []
        self._seen = len(sim.walker.records)
        self._support_start = sim.plant.sole_point("LR"[sim.walker.support])

    def update(self) -> bool:
        """Record a landing if one happened since the last call; True if so."""
        w = self.sim.walker
        if len(w.records) <= self._seen:
            return False
        self._seen = len(w.records)  # a landing: the roles have just swapped
        self.truths.append(step_truth(self.sim, w.records[-1], self._support_start))
        self._support_start = self.sim.plant.sole_point("LR"[w.support])
        return True


def run_episode(params: Params = DEFAULT_PARAMS, terrain: Terrain | None = None,
                steps: int = 10, max_time_s: float | None = None, record_every: int = 0,
                sim: Simulation | None = None,
                check_every: int = 20) -> tuple[Simulation, EpisodeLog]:
    """Walk until ``steps`` steps have landed, a fall, or ``max_time_s``."""
    sim = sim or Simulation(params, terrain)
    if sim.plant.terrain is not terrain and terrain is not None:
        sim.reset(terrain)
    if max_time_s is None:
        max_time_s = params.gait.course_time_limit_s(steps)
    log = EpisodeLog()
    w = sim.walker
    limits = w.dob.limits
    n = int(round(max_time_s / params.sim.dt_s))
    landings = LandingTracker(sim)
    log.truth = landings.truths
    for i in range(n):
        tau = sim.tick()
        np.maximum(log.max_abs_tau, np.abs(tau), out=log.max_abs_tau)
        log.saturated_ticks += bool(np.any(np.abs(tau) >= limits - 1e-9))
        log.ticks += 1
        if i % check_every == 0:
            if sim.check_fall():
                break
            if w.phase in (Phase.SWING, Phase.ARC):
                log.max_support_roll_deg = max(log.max_support_roll_deg, support_roll_deg(sim))
        if record_every and i % record_every == 0:
            _record(log, sim, tau)
        landings.update()
        if len(landings.truths) >= steps:
            break
    log.fallen, log.fall_reason, log.steps = sim.fallen, sim.fall_reason, len(w.records)
    return sim, log


def support_roll_deg(sim: Simulation) -> float:
    """The support foot's angle to the ground under it (``EpisodeLog.max_support_roll_deg``)."""
    side = "LR"[sim.walker.support]
    heel, _, toe = _foot_span(sim, side)
    pitch = math.degrees(sim.plant.foot_pitch_rad(side))
    ter = sim.plant.terrain
    return min(abs(pitch - ter.angle_deg(heel)), abs(pitch - ter.angle_deg(toe)))


def _foot_span(sim: Simulation, side: str) -> tuple[float, float, float]:
    """World x of heel, sole centre and toe of one foot (ground truth)."""
    p, r = sim.plant, sim.params.robot
    m, d = p.model, p.data
    R = d.xmat[m.body(f"{side}_foot").id].reshape(3, 3)
    ux = R[0, 0]  # cos of the sole's inclination
    x0 = p.sole_point(side)[0]
    return x0 - r.L8_heel_m * ux, x0 + 0.5 * (r.L7_toe_m - r.L8_heel_m) * ux, x0 + r.L7_toe_m * ux


def step_truth(sim: Simulation, rec, support_start) -> StepTruth:
    p = sim.plant
    ter = p.terrain
    landed, support = "LR"[rec.support], "LR"[1 - rec.support]
    spans = {s: _foot_span(sim, s) for s in (landed, support)}
    angles = {s: {ter.angle_deg(x) for x in (sp[0], sp[2])} for s, sp in spans.items()}
    one = angles[landed] == angles[support] and len(angles[landed]) == 1
    both_on_slope = one and next(iter(angles[landed])) != 0.0
    now = p.sole_point(support)
    slip = float(np.hypot(now[0] - support_start[0], now[1] - support_start[1]))
    return StepTruth(rec.step, rec.estimate_deg, ter.angle_deg(spans[landed][1]), both_on_slope,
                     spans[landed][1], spans[support][1], slip)


def _record(log: EpisodeLog, sim: Simulation, tau: np.ndarray) -> None:
    w, p, k = sim.walker, sim.plant, sim.walker.kin
    log.t.append(p.data.time)
    log.q.append(p.q.copy())
    log.tau.append(tau.copy())
    log.hip.append((p.hip_x_m(), p.hip_z_m()))
    log.soles.append((*p.sole_point("L"), *p.sole_point("R")))
    log.cog.append(k.cog.copy())
    log.cog_target.append((w.sx_d, w.sy_d))
    log.tip.append(k.pts[7].copy())
    moving = w.phase in (Phase.SWING, Phase.ARC)
    log.tip_ref.append(w.tip_reference[0, :2].copy() if moving else (np.nan, np.nan))
    log.torso_deg.append(math.degrees(k.th[3]) - 90.0)
    log.phase.append(int(w.phase))
    log.support.append(w.support)
    log.estimate_deg.append(w.slope_estimate_deg)
    side = "LR"[w.support]
    log.true_support_deg.append(p.terrain.angle_deg(p.sole_point(side)[0]))
    log.sticks.append(stick_points(p))


def stick_points(plant) -> np.ndarray:
    """World (x, z) of ``STICK_POINTS`` (ground truth, for drawing)."""
    m, d = plant.model, plant.data
    pts = []
    for name, kind in STICK_POINTS:
        v = d.site_xpos[m.site(name).id] if kind == "site" else d.xpos[m.body(name).id]
        pts.append((v[0], v[2]))
    return np.array(pts)
