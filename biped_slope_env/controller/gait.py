"""The gait state machine of ``walker.py``, compiled: one call per control tick.

``walker.py`` explains what the phases do and why; this module is the same logic written for
numba, so that a tick costs a few microseconds rather than the tens a Python state machine costs
(issue 5: the controller must cost no more than the physics). The functions keep the phases'
structure (``_double_support``, ``_land``, ``start_step``, ``_single_support``,
``_inclinometer``, ``_touchdown``) and name the equations they implement; state lives in one
float64 workspace (``WS_*`` offsets below) that ``Walker`` views by name from Python.

Everything the tick needs is in the workspace, so the compiled call takes seven arguments
(time, encoders, velocities, touch forces, the workspace, the joint permutation, where the
torques go): each argument numba unboxes costs about 0.15 µs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .command import joint_command
from .dob import QD_PREV, TAU
from .inclinometer import swing_gravity_error
from .kinematics import KIN_SIZE, chain_kinematics, kin_views
from .slope import (
    ARC_SIZE,
    T_STOP,
    TH6_0,
    arc_reference,
    arc_start,
    arc_stop,
    slope_from_foot_angle,
)
from .slope import SIGN as ARC_SIGN
from .trajectory import swing_reference

__all__ = ["gait_tick", "start_step", "workspace_views", "workspace_size", "FIRST_CONTACT"]

# --- tuning of the state machine (walker.py explains each) ------------------------------------
ARC_BLOCK_RAD = math.radians(1.5)  # foot-angle error that means the arc is blocked
ARC_MAX_RAD = math.radians(40.0)  # the arc never rotates further than this
MIN_AIRBORNE_S = 0.1  # a touch counts as a landing only after this long off the ground
LIFTOFF_FRACTION = 0.25  # ... and not in this first fraction of the swing period
ESTIMATE_WINDOW_S = 0.1  # average the landed foot's angle over the end of double support
COG_RATE_M_S = 0.05  # the COG-x target moves no faster than this [m/s]
INCL_EVERY = 4  # evaluate the inclinometer every this many ticks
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

# phases (walker.Phase)
SETTLE, SWING, ARC, DOUBLE = 0, 1, 2, 3
# how the swing foot first touched (StepRecord.first_contact)
FIRST_CONTACT = ("flat", "toe", "heel")

# --- the state vector: every scalar the state machine keeps between ticks ---------------------
(PHASE, SUPPORT, ALPHA,  # phase, support leg (0 left, 1 right), α_s [rad]
 T_PHASE, STEP_INDEX, TICK,  # phase start [s], steps landed, ticks since reset
 T_STEP, START_X, START_Y, START_TH6,  # swing start [s], measured tip [m] and θ6 [rad] there
 AIRBORNE_SINCE, PAUSED_S,  # swing foot off the ground since [s]; swing clock held [s]
 EST_SUM, EST_N,  # double support: Σ and count of the landed foot's angle (Eq. 19) [rad]
 INCL_COUNT, INCL_K, INCL_ERROR,  # inclinometer: accepted fits, ring index, settled error
 PENDING, TARGET_ALPHA, T_PREV,  # |α_s correction| due, where α_s is going [rad]; last tick
 SP_ARC_TOE, SP_ARC_HEEL, SP_LIFT_T,  # support sensors when the arc began; last seen on [s]
 HEEL_STRIKE, T_LAND, FIRST, ARC_BLOCKED,  # Eq. 19 at touchdown, its time, first contact
 REC_STEP, REC_T_LAND, REC_FIRST, REC_HEEL_STRIKE, REC_EST, REC_SUPPORT, REC_BLOCKED,  # landing
 TOUCH_ON, _, _, _,  # the debounced touch sensors (physical order), 1.0 on
 TOUCH_DISAGREE, _, _, _,  # ticks in a row each raw touch reading has disagreed with it
 N_STATE) = range(43)

# --- configuration (constant per walker) ------------------------------------------------------
(C_SETTLE_S, C_DOUBLE_S, C_T_S, C_D_M, C_H_M, C_DESCEND_M_S, C_BLEND_S, C_TOE_M, C_HEEL_M,
 C_TOUCH_N, C_ARMATURE, C_DEBOUNCE_TICKS, N_CFG) = range(13)

# --- workspace layout: (name, size); the inclinometer's ring buffer runs to the end -----------
_SEGMENTS = (("state", N_STATE), ("arc", ARC_SIZE), ("kin", KIN_SIZE), ("ref", 9), ("gains", 8),
             ("targets", 4), ("consts", 5), ("sign", 6), ("dob_state", 24), ("dob_scal", 3),
             ("scratch", 30), ("tau_chain", 6), ("qdd_meas", 6), ("cfg", N_CFG),
             ("model", 23))
_OFFSETS = np.cumsum([0] + [n for _, n in _SEGMENTS])
(WS_STATE, WS_ARC, WS_KIN, WS_REF, WS_GAINS, WS_TARGETS, WS_CONSTS, WS_SIGN, WS_DOB_STATE,
 WS_DOB_SCAL, WS_SCRATCH, WS_TAU_CHAIN, WS_QDD_MEAS, WS_CFG, WS_MODEL, WS_INCL) = (
    int(o) for o in _OFFSETS)
# gains: (Kp, Kv, k1, k2, k3, k4, k5, ω_ref); targets: (sx_d, sy_d, h0, θ6^d)
OMEGA_REF = 7
SX_D, SY_D, H0, TH6_D = 0, 1, 2, 3


def workspace_size(incl_n: int) -> int:
    return WS_INCL + incl_n


@njit(cache=True)
def workspace_views(ws):
    """Named views of the workspace (in Python and in compiled code alike)."""
    return (ws[WS_STATE:WS_ARC], ws[WS_ARC:WS_KIN], ws[WS_KIN:WS_REF],
            ws[WS_REF:WS_GAINS].reshape((3, 3)), ws[WS_GAINS:WS_TARGETS],
            ws[WS_TARGETS:WS_CONSTS], ws[WS_CONSTS:WS_SIGN], ws[WS_SIGN:WS_DOB_STATE],
            ws[WS_DOB_STATE:WS_DOB_SCAL].reshape((4, 6)), ws[WS_DOB_SCAL:WS_SCRATCH],
            ws[WS_SCRATCH:WS_TAU_CHAIN].reshape((5, 6)), ws[WS_TAU_CHAIN:WS_QDD_MEAS],
            ws[WS_QDD_MEAS:WS_CFG], ws[WS_CFG:WS_MODEL], ws[WS_MODEL:WS_INCL], ws[WS_INCL:])


@njit(cache=True)
def _block_sum(a, lo, n):
    """numpy's summation of one block (n <= 128): eight accumulators, then the rest."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        j = lo + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True)
def _pairwise_sum(a):
    """numpy's pairwise summation, bit for bit (so the compiled mean equals ``a.mean()``).

    numpy halves the array (on multiples of 8) until blocks of at most 128 remain. The recursion
    is unrolled onto an explicit stack: numba cannot load a cached recursive function.
    """
    los = np.empty(64, np.int64)
    ns = np.empty(64, np.int64)
    stage = np.zeros(64, np.int64)  # 0: split, 1: left done, 2: both done
    vals = np.empty(64)
    top, nv = 0, 0
    los[0], ns[0] = 0, a.size
    while top >= 0:
        lo, n = los[top], ns[top]
        if n <= 128:
            vals[nv] = _block_sum(a, lo, n)
            nv += 1
            top -= 1
            continue
        n2 = n // 2
        n2 -= n2 % 8
        if stage[top] == 2:  # both halves summed: combine them
            vals[nv - 2] = vals[nv - 2] + vals[nv - 1]
            nv -= 1
            stage[top] = 0
            top -= 1
            continue
        stage[top] += 1
        lo_child, n_child = (lo, n2) if stage[top] == 1 else (lo + n2, n - n2)
        top += 1
        los[top], ns[top], stage[top] = lo_child, n_child, 0
    return vals[0]


# --- the tick ---------------------------------------------------------------------------------
@njit(cache=True)
def gait_tick(t, q, qd, touch, ws, perm, out):
    """One control tick: encoders (physical order), touch forces and time in; the torques
    (physical order, N·m) go to ``out`` and to the DOB's state (``dob.TAU`` row). Returns True
    when a step has just landed (the roles have swapped and the ``REC_*`` entries of the state
    describe the landing)."""
    (s, arc, kin, ref, gains, targets, consts, sign, dob_state, dob_scal, scratch, tau_chain,
     qdd_meas, cfg, model, incl) = workspace_views(ws)
    s[TICK] += 1
    chain_kinematics(s[ALPHA], q, qd, int(s[SUPPORT]), perm, sign, model, kin)
    on = _debounce(touch, cfg[C_TOUCH_N], cfg[C_DEBOUNCE_TICKS], s)
    sw = 2 * (1 - int(s[SUPPORT]))
    sp = 2 * int(s[SUPPORT])
    sw_toe, sw_heel = on[sw] > 0, on[sw + 1] > 0
    sp_toe, sp_heel = on[sp] > 0, on[sp + 1] > 0
    phase = int(s[PHASE])
    landed = False
    if phase == SETTLE or phase == DOUBLE:
        hold = True
        landed = _double_support(t, q, qd, perm, s, kin, targets, sign, cfg, model,
                                 sw_toe and sw_heel and sp_toe and sp_heel)
    else:
        hold = False
        _single_support(t, qd, perm, s, arc, kin, ref, gains, targets, sign, dob_state,
                        dob_scal, tau_chain, qdd_meas, cfg, model, incl, sw_toe, sw_heel,
                        sp_toe, sp_heel)
    m = 0 if hold else (3 if int(s[PHASE]) == ARC else 2)
    # Eq. 4, the COG targets, Eq. 5-12 and the DOB (command.py)
    joint_command(m, int(s[SUPPORT]), s[ALPHA], kin, ref, gains, targets, consts, perm, sign,
                  qd, dob_state, dob_scal, scratch)
    tau = dob_state[TAU]
    for j in range(6):
        out[j] = tau[j]
    return landed


@njit(cache=True)
def _debounce(touch, threshold, need, s):
    """The touch sensors' on/off states: a sensor changes state once its raw reading (force over
    ``threshold``) has disagreed with it for ``need`` ticks in a row (1: the raw reading)."""
    on = s[TOUCH_ON:TOUCH_ON + 4]
    n = s[TOUCH_DISAGREE:TOUCH_DISAGREE + 4]
    for i in range(4):
        raw = 1.0 if touch[i] > threshold else 0.0
        if raw == on[i]:
            n[i] = 0.0
        else:
            n[i] += 1.0
            if n[i] >= need:
                on[i] = raw
                n[i] = 0.0
    return on


# --- phases -----------------------------------------------------------------------------------
@njit(cache=True)
def _double_support(t, q, qd, perm, s, kin, targets, sign, cfg, model, all_four_on):
    """SETTLE and DOUBLE: joints damped; the estimate refined (Eq. 19); then the next swing."""
    phase = int(s[PHASE])
    duration = cfg[C_SETTLE_S] if phase == SETTLE else cfg[C_DOUBLE_S]
    elapsed = t - s[T_PHASE]
    if phase == DOUBLE and elapsed > duration - ESTIMATE_WINDOW_S:
        if all_four_on:  # both soles flat: the relative angle is the ground's
            _, _, _, th, _, _, _, _, _, _, _ = kin_views(kin)
            s[EST_SUM] += slope_from_foot_angle(th[6])
            s[EST_N] += 1
    if elapsed < duration:
        return False
    landed = phase == DOUBLE
    if landed:
        _land(s)
    s[PHASE] = SWING
    s[T_PHASE] = t
    chain_kinematics(s[ALPHA], q, qd, int(s[SUPPORT]), perm, sign, model, kin)
    start_step(t, s, kin, targets)
    return landed


@njit(cache=True)
def _land(s):
    """Swap roles: the landed foot becomes the support with α_s = its estimate (Eq. 20 next)."""
    est = s[EST_SUM] / s[EST_N] if s[EST_N] > 0 else s[HEEL_STRIKE]
    swing = 1.0 - s[SUPPORT]
    s[REC_STEP] = s[STEP_INDEX]
    s[REC_T_LAND] = s[T_LAND]
    s[REC_FIRST] = s[FIRST]
    s[REC_HEEL_STRIKE] = s[HEEL_STRIKE]
    s[REC_EST] = est
    s[REC_SUPPORT] = swing
    s[REC_BLOCKED] = s[ARC_BLOCKED]
    s[STEP_INDEX] += 1
    s[SUPPORT] = swing
    s[ALPHA] = est


@njit(cache=True)
def start_step(t, s, kin, targets):
    """A new step begins at ``t`` from the posture in ``kin`` (this tick's kinematics)."""
    _, _, pts, th, _, _, _, cog, _, _, _ = kin_views(kin)
    s[T_STEP] = t
    s[START_X] = pts[7, 0]
    s[START_Y] = pts[7, 1]
    s[START_TH6] = th[6]
    targets[SX_D] = cog[0]  # targets are in the support frame: restart from the COG
    s[AIRBORNE_SINCE] = math.inf
    s[ARC_BLOCKED] = 0.0
    s[EST_SUM] = 0.0
    s[EST_N] = 0.0
    s[INCL_COUNT] = 0.0
    s[INCL_K] = 0.0
    s[PAUSED_S] = 0.0
    s[PENDING] = 0.0
    s[TARGET_ALPHA] = s[ALPHA]
    s[T_PREV] = t


@njit(cache=True)
def _single_support(t, qd, perm, s, arc, kin, ref, gains, targets, sign, dob_state, dob_scal,
                    tau_chain, qdd_meas, cfg, model, incl, sw_toe, sw_heel, sp_toe, sp_heel):
    """SWING (Eq. 2-3, 20, with the inclinometer) and ARC (Eq. 13-18)."""
    _, _, pts, th, _, _, _, _, _, _, _ = kin_views(kin)
    dt = t - s[T_PREV]
    s[T_PREV] = t
    if int(s[PHASE]) == SWING:
        airborne = not (sw_toe or sw_heel)
        if airborne and s[AIRBORNE_SINCE] == math.inf:
            s[AIRBORNE_SINCE] = t
        if airborne and t - s[T_STEP] - s[PAUSED_S] > INCL_MIN_SWING_S:
            _inclinometer(s, kin, qd, perm, sign, dob_state, dob_scal, tau_chain, qdd_meas,
                          cfg, model, incl, dt)
        # hover (hold the step clock) while a large correction of α_s is still due
        if s[PENDING] > PAUSE_ABOVE_RAD and s[PAUSED_S] < MAX_PAUSE_S:
            s[PAUSED_S] += dt
        tau = t - s[T_STEP] - s[PAUSED_S]
        # a touch in the first part of the swing is a scuff (the foot is still behind the
        # support foot and cannot be landing): keep swinging
        landed_ok = (t - s[AIRBORNE_SINCE] > MIN_AIRBORNE_S
                     and tau > LIFTOFF_FRACTION * cfg[C_T_S])
        if landed_ok and (sw_toe or sw_heel):
            if sw_toe and sw_heel:
                s[FIRST] = 0.0  # flat
                _touchdown(t, s, th)
                return
            s[FIRST] = 1.0 if sw_toe else 2.0
            arc_start(arc, 1.0 if sw_toe else -1.0, pts[7, 0], pts[7, 1], th[6], t,
                      cfg[C_TOE_M], cfg[C_HEEL_M], gains[OMEGA_REF])
            s[SP_ARC_TOE] = 1.0 if sp_toe else 0.0
            s[SP_ARC_HEEL] = 1.0 if sp_heel else 0.0
            s[SP_LIFT_T] = t
            s[PHASE] = ARC
        else:
            # Eq. 2-3 rotated by the support plane (Eq. 20), blended from the measured start
            targets[TH6_D] = swing_reference(
                tau, cfg[C_D_M], cfg[C_H_M], cfg[C_T_S], cfg[C_DESCEND_M_S], cfg[C_BLEND_S],
                s[ALPHA], s[START_X], s[START_Y], s[START_TH6], ref[0], ref[1], ref[2])
            return
    # ARC (Eq. 13-18)
    other_end = sw_heel if arc[ARC_SIGN] > 0 else sw_toe
    if other_end or t - arc[T_STOP] > ARC_BLOCKED_LAND_S:
        _touchdown(t, s, th)
        return
    x, y, th_ref, xd, yd, thd, xdd, ydd, thdd = arc_reference(arc, t)
    lifted = (s[SP_ARC_TOE] > 0 and not sp_toe) or (s[SP_ARC_HEEL] > 0 and not sp_heel)
    if not lifted:
        s[SP_LIFT_T] = t
    rocking = t - s[SP_LIFT_T] > ROCK_DEBOUNCE_S  # a support sensor stayed off
    if t < arc[T_STOP] and (abs(th_ref - th[6]) > ARC_BLOCK_RAD or rocking
                       or abs(th_ref - arc[TH6_0]) > ARC_MAX_RAD):
        arc_stop(arc, t)  # blocked: hold the pose reached (Case 2)
        s[ARC_BLOCKED] = 1.0
        x, y, th_ref, xd, yd, thd, xdd, ydd, thdd = arc_reference(arc, t)
    ref[0, 0], ref[0, 1], ref[0, 2] = x, y, th_ref
    ref[1, 0], ref[1, 1], ref[1, 2] = xd, yd, thd
    ref[2, 0], ref[2, 1], ref[2, 2] = xdd, ydd, thdd
    targets[TH6_D] = th_ref  # Eq. 17-18


@njit(cache=True)
def _inclinometer(s, kin, qd, perm, sign, dob_state, dob_scal, tau_chain, qdd_meas, cfg, model,
                  incl, dt):
    """Gravity from the swing leg's torques; re-anchor α_s when it has settled."""
    if int(s[TICK]) % INCL_EVERY == 0:
        # the torque applied last tick and the acceleration it produced, from the encoders
        # (the commanded q̈ instead left a 0.1° bias: the DOB tracks it only approximately)
        err, scale = swing_gravity_error(kin, int(s[SUPPORT]), perm, sign, dob_state[TAU], qd,
                                         dob_state[QD_PREV], dob_scal[1], model,
                                         cfg[C_ARMATURE], tau_chain, qdd_meas)
        n = incl.size
        if abs(scale - 1.0) < INCL_SCALE_TOL:
            k = int(s[INCL_K])
            incl[k] = err
            s[INCL_K] = (k + 1) % n
            s[INCL_COUNT] += 1
        else:
            s[INCL_COUNT] = 0  # the model does not explain the torques: start over
        if s[INCL_COUNT] >= n:
            if incl.max() - incl.min() < INCL_SPREAD_RAD:
                e = _pairwise_sum(incl) / n
                s[INCL_ERROR] = e
                if abs(e) > REANCHOR_DEADBAND_RAD:
                    s[TARGET_ALPHA] = s[ALPHA] + e
                    s[INCL_COUNT] = 0  # wait for a fresh window after the move
    # move α_s towards the target at a bounded rate (Eq. 20's rotation follows it)
    d = s[TARGET_ALPHA] - s[ALPHA]
    step = REANCHOR_RATE_RAD_S * dt
    s[ALPHA] += min(max(d, -step), step)
    s[PENDING] = abs(s[TARGET_ALPHA] - s[ALPHA])


@njit(cache=True)
def _touchdown(t, s, th):
    """Both ends touch: Eq. 19, then double support."""
    s[HEEL_STRIKE] = slope_from_foot_angle(th[6])
    s[T_LAND] = t
    s[PHASE] = DOUBLE
    s[T_PHASE] = t
