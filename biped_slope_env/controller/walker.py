"""The gait state machine: encoders, touch sensors and time in, joint torques out.

One step (support leg fixed, the other leg swings):

``SWING``     Eq. 2-3 rotated by the support plane's estimate (Eq. 20), blended from where the
              foot really is; PD of Eq. 4; Eq. 5-12 give the joint accelerations; the DOB makes
              them hold. After T the foot keeps descending until a touch sensor fires.
``ARC``       Toe first (upslope) or heel first (downslope): the arched reference of Eq. 13-18
              about the touching point, with θ6 in the primary task (3 rows), until the other
              end touches. If the rotation is blocked (the foot straddles a ridge, the angle
              error exceeds ``ARC_BLOCK_RAD``) the arc stops and the foot is taken as landed.
``DOUBLE``    Both ends of the swing foot touch: the slope estimate is the foot's angle
              (Eq. 19) refined while the foot settles; joints are damped (no position servo
              pushing on the closed chain: a DOB holding a grounded foot winds up). After
              ``double_support_s`` the roles swap; the landed foot becomes the base with
              α_s = its estimate, and the next step's reference is rotated by it (Eq. 20).

The controller's own frame has its origin at the support sole point, x forward and y up as it
believes them (its only notion of "up" is the chain of encoder angles from a support foot
whose inclination it estimated). It never sees the simulator.

Flat-ground drift, and the estimate refined in double support
-------------------------------------------------------------
The paper reads the slope at the instant of heel strike. On a sampled touch sensor the heel
"touches" while the sole is still rotating and the contact is still compressing, and each step
inherits the previous step's error (the estimate is dead reckoning through the support foot).
Instead, the estimate is the mean foot angle over the last ``ESTIMATE_WINDOW_S`` of double
support, while all four touch sensors report contact (both soles flat, so the chain's base
angle is right and the landed foot's angle is the ground's); the
heel-strike value (the paper's Eq. 19) is kept beside it in the record.

Downslopes: where the paper is thin, and what this controller does
------------------------------------------------------------------
The paper only says the upslope method "can be extended" to the heel. Taken literally, the
heel-first arc rotates the foot toe-down about its heel; when the foot straddles the slope's
ridge the ridge blocks that rotation. Measured on this model at -3°: the arc pressed the swing
foot into the ridge, the reaction rolled the support foot 5.9° toe-up (invisible to encoders),
and the estimate read -8.8°. What this controller does, with the robot's own sensors only:

1. the arc stops as soon as the support foot rocks: a support touch sensor that was on when
   the arc began stays off for ``ROCK_DEBOUNCE_S``. It also stops when the rotation is blocked
   (foot-angle error over ``ARC_BLOCK_RAD``). A stopped arc whose other end never touches
   lands after ``ARC_BLOCKED_LAND_S``;
2. in single support, an inclinometer built from the swing leg's own torques
   (``inclinometer.py``) measures gravity's direction in the controller's frame. Once its
   reading has settled (``INCL_WINDOW_S`` with a spread under ``INCL_SPREAD_RAD``) and differs
   from α_s by more than ``REANCHOR_DEADBAND_RAD``, α_s moves towards it at
   ``REANCHOR_RATE_RAD_S``, and with it the swing plan (Eq. 20) and the torso and COG targets.
   This catches a support foot that rolled over the ridge;
3. while a correction larger than ``PAUSE_ABOVE_RAD`` is due, the swing clock is held (the
   foot hovers), at most ``MAX_PAUSE_S`` per step. The first foot on the slope therefore lands
   with a good estimate.

Measured (benchmarks/slope_range.py): -3, -5, -7.18 and -10° walk 10 steps with every on-slope
estimate within 0.10°. Item 2 also bounds the flat-ground drift: every landing within 0.1°.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..params import Gains, Params
from .command import joint_command
from .dob import DisturbanceObserver
from .inclinometer import swing_gravity_error
from .kinematics import PERM, SIGN, ChainModel, ChainState, compute
from .slope import Arc, slope_from_foot_angle
from .trajectory import swing_reference

__all__ = ["Walker", "Phase", "StepRecord"]

ARC_BLOCK_RAD = math.radians(1.5)  # foot-angle error that means the arc is blocked
ARC_MAX_RAD = math.radians(40.0)  # the arc never rotates further than this
MIN_AIRBORNE_S = 0.1  # a touch counts as a landing only after this long off the ground
LIFTOFF_FRACTION = 0.25  # ... and not in this first fraction of the swing period
ESTIMATE_WINDOW_S = 0.1  # average the landed foot's angle over the end of double support
COG_RATE_M_S = 0.05  # the COG-x target moves no faster than this [m/s]
# inclinometer (controller/inclinometer.py) and re-anchoring of the support plane estimate
INCL_EVERY = 4  # evaluate it every this many ticks
INCL_MIN_SWING_S = 0.3  # not before the swing is this old (lift-off transients)
INCL_SCALE_TOL = 0.02  # accept a fit only if |scale - 1| is below this
INCL_WINDOW_S = 0.3  # settled: this long a window ...
INCL_SPREAD_RAD = math.radians(0.3)  # ... spread less than this
REANCHOR_DEADBAND_RAD = math.radians(0.1)  # correct α_s when the settled error exceeds this
REANCHOR_RATE_RAD_S = math.radians(10.0)  # at most this fast
PAUSE_ABOVE_RAD = math.radians(1.0)  # hover the swing foot while a larger correction is due
MAX_PAUSE_S = 2.0  # in total per step
ROCK_DEBOUNCE_S = 0.03  # a support sensor off this long during the arc means rocking
ARC_BLOCKED_LAND_S = 0.3  # a blocked arc whose other end never touches lands after this [s]


class Phase(IntEnum):
    SETTLE = 0
    SWING = 1
    ARC = 2
    DOUBLE = 3


@dataclass
class StepRecord:
    """What the controller knew at the end of one step (its own estimates only)."""

    step: int
    t_land_s: float  # time both ends of the swing foot touched
    first_contact: str  # "toe", "heel" or "flat"
    heel_strike_deg: float  # Eq. 19 at the second touch (the paper's estimate)
    estimate_deg: float  # the estimate taken as the new support plane
    support: int  # the leg that lands and becomes the support (0 left, 1 right)
    arc_blocked: bool = False


class _Refs:
    """The task reference: rows x, ẋ, ẍ of (tip x, tip y, θ6), in one array."""

    def __init__(self) -> None:
        self.buf = np.zeros((3, 3))
        self.x, self.xd, self.xdd = self.buf[0], self.buf[1], self.buf[2]


class Walker:
    """The paper's controller. ``step(t, q, qd, touch)`` returns torques (physical order)."""

    def __init__(self, params: Params, model_mass_scale: float = 1.0,
                 dob_inertia_scale: float = 1.0) -> None:
        self.params = params
        self.model = ChainModel(params.robot, mass_scale=model_mass_scale)
        self.kin = ChainState()
        r = params.robot
        lim = np.array(r.torque_limits_nm * 2)
        self.dob = DisturbanceObserver(params.gains.dob_cutoff_rad_s, params.sim.dt_s, lim)
        self.touch_threshold = r.touch_threshold_n
        # scratch of the compiled command: ẍ_cmd, ψ, q̈ (chain), q̈ (physical), J_n
        self._scratch = np.zeros((5, 6))
        self._xdd_cmd = self._scratch[0, :3]
        self._psi, self._qdd, self._qdd_phys, self._Jn = self._scratch[1:]
        self._ref = _Refs()
        self._targets = np.zeros(4)  # sx_d, sy_d, h0, θ6^d
        self._consts = np.array([self.model.sole_center_m, COG_RATE_M_S * params.sim.dt_s,
                                 self.model.armature, r.sole_mass_kg * r.L0_m**2,
                                 dob_inertia_scale])
        self._tau_chain = np.zeros(6)
        self._qdd_meas = np.zeros(6)
        self._incl_n = max(1, int(round(INCL_WINDOW_S / (INCL_EVERY * params.sim.dt_s))))
        self._incl_buf = np.zeros(self._incl_n)
        self.set_gains(params.gains)
        self._t_prev = 0.0
        self.reset(np.zeros(6), np.zeros(6))

    # --- configuration ---------------------------------------------------------------------
    def set_gains(self, gains: Gains) -> None:
        """Gains in force from now on (the env changes them once per decision period)."""
        self.gains = gains
        self._gains = np.array([gains.Kp, gains.Kv, gains.k1, gains.k2, gains.k3, gains.k4,
                                gains.k5])
        self.dob.set_cutoff(gains.dob_cutoff_rad_s)

    # targets of the performance functions, shared with the compiled command (command.py)
    sx_d = property(lambda self: self._targets[0],
                    lambda self, v: self._targets.__setitem__(0, v), doc="COG x target [m]")
    sy_d = property(lambda self: self._targets[1],
                    lambda self, v: self._targets.__setitem__(1, v), doc="COG y target [m]")
    h0 = property(lambda self: self._targets[2],
                  lambda self, v: self._targets.__setitem__(2, v),
                  doc="COG height above the support plane [m]")
    th6_d = property(lambda self: self._targets[3],
                     lambda self, v: self._targets.__setitem__(3, v),
                     doc="swing-foot link angle target θ6^d [rad]")

    def reset(self, q: np.ndarray, qd: np.ndarray, support: int = 1) -> None:
        """Start standing in double support on ground known to be flat (α_s = 0)."""
        self.support = support
        self.alpha = 0.0  # support plane inclination estimate [rad]
        self.phase = Phase.SETTLE
        self.t_phase = 0.0
        self.step_index = 0
        self.records: list[StepRecord] = []
        self.arc: Arc | None = None
        self.first_contact = "flat"
        self.heel_strike = 0.0
        self.airborne_since = math.inf
        self._est_sum = 0.0
        self._est_n = 0
        self._tick = 0
        self.incl_error = math.nan  # latest settled inclinometer error [rad] (nan: none yet)
        self.dob.reset(qd)
        compute(self.model, self.kin, self.alpha, q, qd, support)
        # COG-height target: the standing posture's height above the support plane
        self.h0 = float(self.kin.cog[1])
        self.sx_d = float(self.kin.cog[0])
        self.sy_d = self.h0
        self.th6_d = self.kin.th[6]
        self._start_step_state(0.0)

    @property
    def slope_estimate_deg(self) -> float:
        """The support plane's inclination as the controller believes it [deg]."""
        return math.degrees(self.alpha)

    @property
    def swing(self) -> int:
        return 1 - self.support

    @property
    def swing_clock(self) -> float:
        """Time into the current swing, pauses excluded, as a fraction of T (0 outside swing)."""
        if self.phase in (Phase.SWING, Phase.ARC):
            return (self._t_prev - self.t_step - self.paused_s) / self.params.gait.T_s
        return 0.0

    def tracking_errors(self) -> tuple[float, float, float, float, float, float]:
        """The controller's own errors: tip x, tip y [m], COG x, COG y [m], θ3, θ6 [rad].

        Tip and foot-angle errors are zero outside single support (no tip reference then).
        """
        k = self.kin
        moving = self.phase in (Phase.SWING, Phase.ARC)
        ex = self._ref.x[0] - k.pts[7, 0] if moving else 0.0
        ey = self._ref.x[1] - k.pts[7, 1] if moving else 0.0
        e6 = self.th6_d - k.th[6] if moving else 0.0
        return (float(ex), float(ey), float(self.sx_d - k.cog[0]), float(self.sy_d - k.cog[1]),
                float(0.5 * math.pi - k.th[3]), float(e6))

    # --- the tick ---------------------------------------------------------------------------
    def step(self, t: float, q: np.ndarray, qd: np.ndarray, touch: np.ndarray) -> np.ndarray:
        self._q, self._qd = q, qd
        self._tick += 1
        kin = compute(self.model, self.kin, self.alpha, q, qd, self.support)
        thr = self.touch_threshold
        sw = 2 * self.swing
        sp = 2 * self.support
        sw_toe, sw_heel = touch[sw] > thr, touch[sw + 1] > thr
        sp_toe, sp_heel = touch[sp] > thr, touch[sp + 1] > thr
        sp_flat = sp_toe and sp_heel
        if self.phase == Phase.SETTLE or self.phase == Phase.DOUBLE:
            hold = self._double_support(t, kin, sw_toe, sw_heel, sp_flat)
        else:
            hold = False
            self._single_support(t, kin, sw_toe, sw_heel, sp_toe, sp_heel)

        m = 0 if hold else (3 if self.phase == Phase.ARC else 2)
        ref, dob = self._ref, self.dob
        # Eq. 4, the COG targets, Eq. 5-12 and the DOB, in one compiled call (command.py)
        joint_command(m, self.support, self.alpha, kin.buf, ref.buf, self._gains,
                      self._targets, self._consts, PERM, SIGN, qd, dob.state, dob.scal,
                      self._scratch)
        return dob.tau

    # --- phases -----------------------------------------------------------------------------
    def _double_support(self, t, kin, sw_toe, sw_heel, sp_flat) -> bool:
        p = self.params.gait
        duration = p.settle_s if self.phase == Phase.SETTLE else p.double_support_s
        elapsed = t - self.t_phase
        if self.phase == Phase.DOUBLE and elapsed > duration - ESTIMATE_WINDOW_S:
            if sw_toe and sw_heel and sp_flat:  # both soles flat: relative angle is the ground's
                self._est_sum += slope_from_foot_angle(kin.th[6])
                self._est_n += 1
        if elapsed < duration:
            return True
        if self.phase == Phase.DOUBLE:
            self._land(t)
        self.phase = Phase.SWING
        self.t_phase = t
        compute(self.model, self.kin, self.alpha, self._q, self._qd, self.support)
        self._start_step_state(t)
        return True

    def _land(self, t: float) -> None:
        """Swap roles: the landed foot becomes the support with α_s = its estimate."""
        est = self._est_sum / self._est_n if self._est_n else self.heel_strike
        self.records.append(StepRecord(
            step=self.step_index, t_land_s=self.t_land, first_contact=self.first_contact,
            heel_strike_deg=math.degrees(self.heel_strike), estimate_deg=math.degrees(est),
            support=self.swing, arc_blocked=self.arc_blocked,
        ))
        self.step_index += 1
        self.support = self.swing
        self.alpha = est

    def _start_step_state(self, t: float) -> None:
        kin = self.kin
        self.t_step = t
        self.start_tip = (float(kin.pts[7, 0]), float(kin.pts[7, 1]))
        self.start_th6 = float(kin.th[6])
        self.sx_d = float(kin.cog[0])  # targets are in the support frame: restart from the COG
        self.airborne_since = math.inf
        self.arc = None
        self.arc_blocked = False
        self._est_sum = 0.0
        self._est_n = 0
        self._incl_count = 0
        self._incl_k = 0
        self.paused_s = 0.0  # swing clock held this long in this step [s]
        self.pending = 0.0  # |α_s correction| still to apply [rad]
        self._target_alpha = self.alpha
        self._t_prev = t

    def _single_support(self, t, kin, sw_toe, sw_heel, sp_toe, sp_heel) -> None:
        p = self.params.gait
        dt = t - self._t_prev
        self._t_prev = t
        if self.phase == Phase.SWING:
            airborne = not (sw_toe or sw_heel)
            if airborne and self.airborne_since == math.inf:
                self.airborne_since = t
            if airborne and t - self.t_step - self.paused_s > INCL_MIN_SWING_S:
                self._inclinometer(kin, dt)
            # hover (hold the step clock) while a large correction of α_s is still due
            if (self.pending > PAUSE_ABOVE_RAD and self.paused_s < MAX_PAUSE_S):
                self.paused_s += dt
            tau = t - self.t_step - self.paused_s
            # a touch in the first part of the swing is a scuff (the foot is still behind the
            # support foot and cannot be landing): keep swinging
            landed_ok = (t - self.airborne_since > MIN_AIRBORNE_S
                         and tau > LIFTOFF_FRACTION * p.T_s)
            if landed_ok and (sw_toe or sw_heel):
                if sw_toe and sw_heel:
                    self.first_contact = "flat"
                    self._touchdown(t, kin)
                    return
                sign = 1 if sw_toe else -1
                self.first_contact = "toe" if sw_toe else "heel"
                self.arc = Arc(sign, kin.pts[7, 0], kin.pts[7, 1], kin.th[6], t,
                               self.model.toe_m, self.model.heel_m, self.gains.omega_ref_rad_s)
                self._sp_at_arc = (sp_toe, sp_heel)
                self._sp_lift_t = t
                self.phase = Phase.ARC
            else:
                self._swing_reference(tau, p)
                return
        # ARC (Eq. 13-18)
        arc = self.arc
        other_end = sw_heel if arc.sign > 0 else sw_toe
        if other_end or t - arc.t_stop > ARC_BLOCKED_LAND_S:
            self._touchdown(t, kin)
            return
        x, y, th, xd, yd, thd, xdd, ydd, thdd = arc.reference(t)
        lifted = (self._sp_at_arc[0] and not sp_toe) or (self._sp_at_arc[1] and not sp_heel)
        if not lifted:
            self._sp_lift_t = t
        rocking = t - self._sp_lift_t > ROCK_DEBOUNCE_S  # a support sensor stayed off
        if t < arc.t_stop and (abs(th - kin.th[6]) > ARC_BLOCK_RAD or rocking
                               or abs(th - arc.th6_0) > ARC_MAX_RAD):
            arc.stop(t)  # blocked: hold the pose reached (Case 2)
            self.arc_blocked = True
            x, y, th, xd, yd, thd, xdd, ydd, thdd = arc.reference(t)
        r = self._ref
        r.x[0], r.x[1], r.x[2] = x, y, th
        r.xd[0], r.xd[1], r.xd[2] = xd, yd, thd
        r.xdd[0], r.xdd[1], r.xdd[2] = xdd, ydd, thdd
        self.th6_d = th  # Eq. 17-18

    def _inclinometer(self, kin, dt: float) -> None:
        """Gravity from the swing leg's torques; re-anchor α_s when it has settled."""
        if self._tick % INCL_EVERY == 0:
            # the torque applied last tick and the acceleration it produced, from the encoders
            # (the commanded q̈ instead left a 0.1° bias: the DOB tracks it only approximately)
            dob, m = self.dob, self.model
            err, scale = swing_gravity_error(kin.buf, self.support, PERM, SIGN, dob.tau,
                                             self._qd, dob.qd_prev, dob.dt, m.vec, m.armature,
                                             self._tau_chain, self._qdd_meas)
            if abs(scale - 1.0) < INCL_SCALE_TOL:
                self._incl_buf[self._incl_k] = err
                self._incl_k = (self._incl_k + 1) % self._incl_n
                self._incl_count += 1
            else:
                self._incl_count = 0  # the model does not explain the torques: start over
            if self._incl_count >= self._incl_n:
                buf = self._incl_buf
                if buf.max() - buf.min() < INCL_SPREAD_RAD:
                    e = float(buf.mean())
                    self.incl_error = e
                    if abs(e) > REANCHOR_DEADBAND_RAD:
                        self._target_alpha = self.alpha + e
                        self._incl_count = 0  # wait for a fresh window after the move
        # move α_s towards the target at a bounded rate (Eq. 20's rotation follows it)
        d = self._target_alpha - self.alpha
        step = REANCHOR_RATE_RAD_S * dt
        self.alpha += min(max(d, -step), step)
        self.pending = abs(self._target_alpha - self.alpha)

    def _swing_reference(self, tau: float, p) -> None:
        """Eq. 2-3 rotated by the support plane (Eq. 20), blended from the measured start."""
        r = self._ref
        self.th6_d = swing_reference(tau, p.D_m, p.H_m, p.T_s, p.descend_speed_m_s, p.blend_s,
                                     self.alpha, self.start_tip[0], self.start_tip[1],
                                     self.start_th6, r.x, r.xd, r.xdd)

    def _touchdown(self, t: float, kin) -> None:
        """Both ends touch: Eq. 19, then double support."""
        self.heel_strike = slope_from_foot_angle(kin.th[6])
        self.t_land = t
        self.phase = Phase.DOUBLE
        self.t_phase = t
