"""The gait state machine, compiled: one call per control tick (``gait_tick``).

A step runs ``SWING`` -> (``ARC`` on an early toe or heel contact) -> ``DOUBLE``, then the
roles swap (``_land``, ``start_step``). In single support (``_single_support``) the swing tip
follows Eq. 2-3 rotated by the estimate (Eq. 20) and the inclinometer (``_inclinometer``)
re-anchors the support plane; a touch (``_touchdown``) starts the arc of Eq. 13-18 or lands;
in double support (``_double_support``) the joints are damped and the landed foot's angle is
averaged into the estimate (Eq. 19). The rules where the ground changes under a foot (the arc
stopped, a straddling foot re-placed, the weight transfer, the rear foot released behind a foot
on an edge, rocking back) are the named constants below, each used in one place;
``docs/controller.md`` says what the robot senses in each case and why the rule holds.

State lives in one float64 workspace, laid out by ``WORKSPACE``: each block is declared by the
module that owns its data (the kinematics by ``kinematics.KIN``, the DOB by ``dob.DobRow``, the
gains by ``gains.Gain``, ...), and this module only lists them. ``workspace_views`` gives the
blocks by name (``w.gains``, ``w.targets``), in compiled code and in Python alike, and the
scalar blocks are indexed by their enums (``w.gains[Gain.k4]``, ``w.state[State.alpha]``).
Everything the tick needs is in the workspace, so the compiled call takes seven arguments
(time, encoders, velocities, touch forces, the workspace, the joint permutation, where the
torques go): numba unboxes each argument at a cost of about 0.15 µs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .command import SCRATCH, Const, joint_command
from .dob import DOB_STATE_SHAPE, DobRow, DobScalar
from .gains import Gain
from .inclinometer import swing_gravity_error
from .kinematics import KIN, MODEL, chain_kinematics, kin_views, model_views, to_chain
from .layout import Block, fields
from .nullspace import Target
from .slope import Arc, arc_reference, arc_start, arc_stop, slope_from_foot_angle
from .trajectory import swing_reference

__all__ = ["gait_tick", "start_step", "workspace_views", "workspace_size", "WORKSPACE",
           "State", "Touch", "Cfg", "FIRST_CONTACT"]

# --- tuning of the state machine (docs/controller.md explains each rule) ---------------------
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
ROCK_DEBOUNCE_S = 0.03  # a support sensor (or the arc's pivot) off this long: rocking (a ridge)
ARC_BLOCKED_LAND_S = 0.3  # a blocked arc whose other end never touches lands after this [s]
# a foot straddling a ridge is lifted and set down again half a step (D/2) further on, once
REPLACE_LIFT_M = 0.02  # how high it is lifted [m]
REPLACE_S = 0.6  # how long the move takes, before the usual descent [s]
# weight transfer: after a long step (a re-placed foot lands a whole D ahead of the
# support), the rear foot lifts only once the COG is TRANSFER_MARGIN_M ahead
# of the new support's heel, waiting at most TRANSFER_MAX_S, with the COG lowered meanwhile
TRANSFER_STANCE_M = 0.15  # a step is long when the feet are further apart than this [m]
TRANSFER_MARGIN_M = 0.03  # [m]
TRANSFER_LOWER_M = 0.03  # ... by this, for the rest of the step, so that the rear leg reaches [m]
TRANSFER_MAX_S = 2.0  # [s]
# ... and after any other step, until the COG is TRANSFER_SHORT_MARGIN_M ahead of that heel (not
# lowered): on steep uphills the COG can end a double support behind the front foot's heel
TRANSFER_SHORT_MARGIN_M = 0.01  # [m]
# a re-placed foot that lands straddling again rests on the ridge's edge: the rear foot waits until
# the COG is EDGE_MARGIN_M ahead of that foot's heel, and is released once the COG is
# RELEASE_MARGIN_M ahead of it (no position servo; its velocity
# reference rises off the support plane at RELEASE_CLIMB_M_S, about Eq. 3's initial climb rate
# 4H/T at the paper's H and T)
EDGE_MARGIN_M = 0.15  # [m]
RELEASE_MARGIN_M = 0.0  # [m]
RELEASE_CLIMB_M_S = 0.2 / 3.0  # [m/s]
# ... unless the released COG stops short (advancing less than EDGE_STALL_M in EDGE_STALL_S):
# the edge is far enough ahead for that foot to carry it unrolled, and the rear foot swings
EDGE_STALL_S = 0.5  # [s]
EDGE_STALL_M = 0.01  # [m]
# double support ends early once the robot has stood on the landed foot's heel alone (its toe and
# the rear foot off) for ROCK_DEBOUNCE_S with that foot rolled back ROLL_BACK_RAD against the rear
# one since touchdown: it is rocking back, and only the servo can stop that
ROLL_BACK_RAD = math.radians(2.0)

# phases (walker.Phase)
SETTLE, SWING, ARC, DOUBLE = 0, 1, 2, 3
# how the swing foot first touched (StepRecord.first_contact)
FIRST_CONTACT = ("flat", "toe", "heel")

# --- the state: every scalar the state machine keeps between ticks ----------------------------
State = fields("State", (
    "phase", "support", "alpha",  # phase, support leg (0 left, 1 right), α_s [rad]
    "t_phase", "step_index", "tick",  # phase start [s], steps landed, ticks since reset
    "t_step", "start_x", "start_y", "start_th6",  # swing start [s]; tip [m] and θ6 [rad] there
    "airborne_since", "paused_s",  # swing foot off the ground since [s]; swing clock held [s]
    "est_sum", "est_n",  # double support: Σ and count of the landed foot's angle (Eq. 19) [rad]
    "incl_count", "incl_k",  # inclinometer: accepted fits in a row, ring index
    "pending", "target_alpha", "t_prev",  # |α_s correction| due, where α_s goes [rad]; last tick
    "sp_arc_toe", "sp_arc_heel", "sp_lift_t",  # support sensors when the arc began; last on [s]
    "heel_strike", "t_land", "first", "arc_blocked",  # Eq. 19 at touchdown, its time, first contact
    # the last landing (read by Walker into a StepRecord)
    "rec_step", "rec_t_land", "rec_first", "rec_heel_strike", "rec_est", "rec_support",
    "rec_blocked", "rec_replaced", "rec_on_edge", "rec_rocked_back",
    "replaced", "replace_t0", "replace_x0", "replace_y0",  # a re-placement: done, start, from
    "pivot_t",  # ARC: the last time the touching end (the arc's pivot) was on [s]
    "transfer_lower",  # how far the COG is lowered while the rear foot waits (weight transfer) [m]
    "on_edge",  # the landing: a re-placed foot's heel-first arc stopped, its toe finding no ground
    "release",  # the rear foot waits released (the landed foot rests on an edge) ...
    "release_x",  # ... once the COG is past this, RELEASE_MARGIN_M ahead of its heel [m]
    "stall_x", "stall_t",  # ... where the released COG last advanced EDGE_STALL_M, and when
    "heel_alone_t",  # DOUBLE: the last time the robot was not rocking back on the landed heel [s]
))
# the touch sensors (physical order): debounced state (1.0 on), and ticks in a row each raw
# reading has disagreed with it
Touch = fields("Touch", ("on", "disagree"))

# --- configuration (constant per walker) ------------------------------------------------------
Cfg = fields("Cfg", ("settle_s", "double_s", "T_s", "D_m", "H_m", "descend_m_s", "blend_s",
                     "toe_m", "heel_m", "touch_n", "armature_kgm2", "debounce_ticks"))

# --- the workspace: every block, in order; the inclinometer's ring buffer is the tail ---------
WORKSPACE = Block(
    "Workspace",
    ("state", len(State)),
    ("touch", (len(Touch), 4)),
    ("arc", len(Arc)),
    ("kin", KIN.size),
    ("ref", (3, 3)),  # task reference rows x, ẋ, ẍ of (tip x, tip y, θ6)
    ("gains", len(Gain)),
    ("targets", len(Target)),
    ("consts", len(Const)),
    ("sign", 6),  # kinematics.SIGN
    ("dob_state", DOB_STATE_SHAPE),
    ("dob_scal", len(DobScalar)),
    ("scratch", SCRATCH.size),
    ("incl_tau", 6),  # inclinometer scratch: last tick's torques, chain order
    ("incl_qdd", 6),  # ... and the accelerations they produced
    ("incl_qdd_phys", 6),  # ... in physical order
    ("cfg", len(Cfg)),
    ("model", MODEL.size),
    tail="incl",
)
Workspace = WORKSPACE.Views
_W0, _W1, _WS, _W_END = WORKSPACE.start, WORKSPACE.stop, WORKSPACE.shape, WORKSPACE.size


def workspace_size(incl_n: int) -> int:
    return WORKSPACE.size + incl_n


@njit(cache=True, inline="always")
def workspace_views(ws):
    """The workspace as ``Workspace``: its blocks by name (in Python and in compiled code)."""
    return Workspace(
        ws[_W0.state:_W1.state], ws[_W0.touch:_W1.touch].reshape(_WS.touch),
        ws[_W0.arc:_W1.arc], ws[_W0.kin:_W1.kin], ws[_W0.ref:_W1.ref].reshape(_WS.ref),
        ws[_W0.gains:_W1.gains], ws[_W0.targets:_W1.targets], ws[_W0.consts:_W1.consts],
        ws[_W0.sign:_W1.sign], ws[_W0.dob_state:_W1.dob_state].reshape(_WS.dob_state),
        ws[_W0.dob_scal:_W1.dob_scal], ws[_W0.scratch:_W1.scratch],
        ws[_W0.incl_tau:_W1.incl_tau], ws[_W0.incl_qdd:_W1.incl_qdd],
        ws[_W0.incl_qdd_phys:_W1.incl_qdd_phys], ws[_W0.cfg:_W1.cfg], ws[_W0.model:_W1.model],
        ws[_W_END:])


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
    (physical order, N·m) go to ``out`` and to the DOB's state (its ``tau`` row). Returns True
    when a step has just landed (the roles have swapped and the ``rec_*`` entries of the state
    describe the landing)."""
    w = workspace_views(ws)
    s, cfg = w.state, w.cfg
    kin, mv = kin_views(w.kin), model_views(w.model)
    s[State.tick] += 1
    chain_kinematics(s[State.alpha], q, qd, int(s[State.support]), perm, w.sign, mv, kin)
    on = _debounce(touch, cfg[Cfg.touch_n], cfg[Cfg.debounce_ticks], w.touch)
    sw = 2 * (1 - int(s[State.support]))
    sp = 2 * int(s[State.support])
    sw_toe, sw_heel = on[sw] > 0, on[sw + 1] > 0
    sp_toe, sp_heel = on[sp] > 0, on[sp + 1] > 0
    phase = int(s[State.phase])
    landed = False
    if phase == SETTLE or phase == DOUBLE:
        hold = True
        landed = _double_support(t, q, qd, perm, w, kin, mv,
                                 sw_toe and sw_heel and sp_toe and sp_heel,
                                 sw_heel and not (sw_toe or sp_toe or sp_heel))
    else:
        hold = False
        _single_support(t, qd, perm, w, kin, mv, sw_toe, sw_heel, sp_toe, sp_heel)
    m = 0 if hold else (3 if int(s[State.phase]) == ARC else 2)
    # Eq. 4, the COG targets, Eq. 5-12 and the DOB (command.py)
    joint_command(m, int(s[State.support]), s[State.alpha], kin, w, perm, qd)
    tau = w.dob_state[DobRow.tau]
    for j in range(6):
        out[j] = tau[j]
    return landed


@njit(cache=True, inline="always")
def _debounce(touch, threshold, need, tb):
    """The touch sensors' on/off states: a sensor changes state once its raw reading (force over
    ``threshold``) has disagreed with it for ``need`` ticks in a row (1: the raw reading).
    ``tb`` is the ``touch`` block (rows ``Touch``)."""
    on = tb[Touch.on]
    n = tb[Touch.disagree]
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
@njit(cache=True, inline="always")
def _double_support(t, q, qd, perm, w, kin, mv, all_four_on, heel_alone):
    """SETTLE and DOUBLE: joints damped; the estimate refined (Eq. 19); then the next swing,
    early if the robot rocks back onto the landed foot's heel alone (``heel_alone``)."""
    s, cfg = w.state, w.cfg
    phase = int(s[State.phase])
    duration = cfg[Cfg.settle_s] if phase == SETTLE else cfg[Cfg.double_s]
    elapsed = t - s[State.t_phase]
    foot = slope_from_foot_angle(kin.th[6])  # the landed foot's angle (Eq. 19) [rad]
    if phase == DOUBLE and elapsed > duration - ESTIMATE_WINDOW_S:
        if all_four_on:  # both soles flat: the relative angle is the ground's
            s[State.est_sum] += foot
            s[State.est_n] += 1
    # rocking back: on the landed heel alone, that foot rolled back since touchdown
    if phase != DOUBLE or not heel_alone or foot - s[State.heel_strike] < ROLL_BACK_RAD:
        s[State.heel_alone_t] = t
    rocking_back = t - s[State.heel_alone_t] > ROCK_DEBOUNCE_S
    if elapsed < duration and not rocking_back:
        return False
    landed = phase == DOUBLE
    if landed:
        _land(s)
        s[State.rec_rocked_back] = 1.0 if rocking_back else 0.0
    s[State.phase] = SWING
    s[State.t_phase] = t
    chain_kinematics(s[State.alpha], q, qd, int(s[State.support]), perm, w.sign, mv, kin)
    start_step(t, s, kin, w.targets)
    # the COG is to be over the new support foot before the rear foot lifts (weight transfer):
    # after a long step well ahead of its heel, the COG lowered; the rear foot's sole point is
    # the new swing tip, at -stance
    if landed:
        long_step = -kin.pts[7, 0] > TRANSFER_STANCE_M
        margin = TRANSFER_MARGIN_M if long_step else TRANSFER_SHORT_MARGIN_M
        ca = math.cos(s[State.alpha])
        if s[State.on_edge] > 0:
            margin = max(margin, EDGE_MARGIN_M)
            s[State.release] = 1.0
            s[State.release_x] = (RELEASE_MARGIN_M - cfg[Cfg.heel_m]) * ca
            s[State.stall_x] = kin.cog[0]
            s[State.stall_t] = t
        w.targets[Target.sx_min] = (margin - cfg[Cfg.heel_m]) * ca
        s[State.transfer_lower] = TRANSFER_LOWER_M if long_step else 0.0
    return landed


@njit(cache=True, inline="always")
def _land(s):
    """Swap roles: the landed foot becomes the support with α_s = its estimate (Eq. 20 next)."""
    est = s[State.est_sum] / s[State.est_n] if s[State.est_n] > 0 else s[State.heel_strike]
    swing = 1.0 - s[State.support]
    s[State.rec_step] = s[State.step_index]
    s[State.rec_t_land] = s[State.t_land]
    s[State.rec_first] = s[State.first]
    s[State.rec_heel_strike] = s[State.heel_strike]
    s[State.rec_est] = est
    s[State.rec_support] = swing
    s[State.rec_blocked] = s[State.arc_blocked]
    s[State.rec_replaced] = s[State.replaced]
    s[State.rec_on_edge] = s[State.on_edge]
    s[State.step_index] += 1
    s[State.support] = swing
    s[State.alpha] = est


@njit(cache=True, inline="always")
def start_step(t, s, kin, targets):
    """A new step begins at ``t`` from the posture in ``kin`` (this tick's ``Kin``)."""
    s[State.t_step] = t
    s[State.start_x] = kin.pts[7, 0]
    s[State.start_y] = kin.pts[7, 1]
    s[State.start_th6] = kin.th[6]
    targets[Target.sx_d] = kin.cog[0]  # targets are in the support frame: restart from the COG
    s[State.airborne_since] = math.inf
    s[State.arc_blocked] = 0.0
    s[State.est_sum] = 0.0
    s[State.est_n] = 0.0
    s[State.incl_count] = 0.0
    s[State.incl_k] = 0.0
    s[State.paused_s] = 0.0
    s[State.pending] = 0.0
    s[State.target_alpha] = s[State.alpha]
    s[State.t_prev] = t
    s[State.replaced] = 0.0
    s[State.release] = 0.0
    targets[Target.h_drop_d] = 0.0  # the COG back to its height (if a transfer lowered it)
    targets[Target.sx_min] = -math.inf  # no weight transfer (unless the step was long)


@njit(cache=True, inline="always")
def _single_support(t, qd, perm, w, kin, mv, sw_toe, sw_heel, sp_toe, sp_heel):
    """SWING (Eq. 2-3, 20, with the inclinometer) and ARC (Eq. 13-18)."""
    s, cfg, arc, ref, targets = w.state, w.cfg, w.arc, w.ref, w.targets
    pts, th = kin.pts, kin.th
    dt = t - s[State.t_prev]
    s[State.t_prev] = t
    if int(s[State.phase]) == SWING:
        released = False
        airborne = not (sw_toe or sw_heel)
        if airborne and s[State.airborne_since] == math.inf:
            s[State.airborne_since] = t
        if airborne and t - s[State.t_step] - s[State.paused_s] > INCL_MIN_SWING_S:
            _inclinometer(w, kin, mv, qd, perm, dt)
        # hover (hold the step clock) while a large correction of α_s is still due
        if s[State.pending] > PAUSE_ABOVE_RAD and s[State.paused_s] < MAX_PAUSE_S:
            s[State.paused_s] += dt
        # weight transfer: the rear foot stays down (the clock held at the swing's start) until
        # the COG (lowered, after a long step) is over the new support foot
        elif (t - s[State.t_step] - s[State.paused_s] < 0.01
              and s[State.paused_s] < TRANSFER_MAX_S and kin.cog[0] < targets[Target.sx_min]):
            s[State.paused_s] += dt
            targets[Target.h_drop_d] = s[State.transfer_lower]
            if s[State.release] > 0:
                if (kin.cog[0] <= s[State.release_x]
                        or kin.cog[0] > s[State.stall_x] + EDGE_STALL_M):
                    s[State.stall_x] = kin.cog[0]
                    s[State.stall_t] = t
                elif t - s[State.stall_t] > EDGE_STALL_S:
                    # released, the COG stopped short of the bound: no roll is coming. The
                    # bound drops to the COG (the wait ends; should the COG sag back, the rear
                    # foot, servoed again, waits for it as in an ordinary transfer)
                    s[State.release] = 0.0
                    targets[Target.sx_min] = kin.cog[0]
            if s[State.release] > 0 and kin.cog[0] > s[State.release_x]:
                # the COG over the front foot: the reference follows the foot (no position servo)
                s[State.start_x] = kin.pts[7, 0]
                s[State.start_y] = kin.pts[7, 1]
                released = True
        tau = t - s[State.t_step] - s[State.paused_s]
        # a touch in the first part of the swing is a scuff (the foot is still behind the
        # support foot and cannot be landing): keep swinging
        landed_ok = (t - s[State.airborne_since] > MIN_AIRBORNE_S
                     and (tau > LIFTOFF_FRACTION * cfg[Cfg.T_s] or s[State.replaced] > 0))
        if landed_ok and (sw_toe or sw_heel):
            if sw_toe and sw_heel:
                s[State.first] = 0.0  # flat
                _touchdown(t, s, th, False)
                return
            s[State.first] = 1.0 if sw_toe else 2.0
            arc_start(arc, 1.0 if sw_toe else -1.0, pts[7, 0], pts[7, 1], th[6], t,
                      cfg[Cfg.toe_m], cfg[Cfg.heel_m], w.gains[Gain.omega_ref_rad_s])
            s[State.sp_arc_toe] = 1.0 if sp_toe else 0.0
            s[State.sp_arc_heel] = 1.0 if sp_heel else 0.0
            s[State.sp_lift_t] = t
            s[State.pivot_t] = t
            s[State.phase] = ARC
        elif s[State.replaced] > 0:  # the foot is being set down further on
            targets[Target.th6_d] = _replace_reference(t - s[State.replace_t0], s, cfg, ref)
            return
        else:
            # Eq. 2-3 rotated by the support plane (Eq. 20), blended from the measured start
            targets[Target.th6_d] = swing_reference(
                tau, cfg[Cfg.D_m], cfg[Cfg.H_m], cfg[Cfg.T_s], cfg[Cfg.descend_m_s],
                cfg[Cfg.blend_s], s[State.alpha], s[State.start_x], s[State.start_y],
                s[State.start_th6], ref[0], ref[1], ref[2])
            if released:  # ... and it rises off the support plane
                ref[1, 0] = -math.sin(s[State.alpha]) * RELEASE_CLIMB_M_S
                ref[1, 1] = math.cos(s[State.alpha]) * RELEASE_CLIMB_M_S
            return
    # ARC (Eq. 13-18)
    other_end = sw_heel if arc[Arc.sense] > 0 else sw_toe
    if other_end or t - arc[Arc.t_stop] > ARC_BLOCKED_LAND_S:
        if not other_end and arc[Arc.sense] < 0 and s[State.replaced] == 0:
            # on the heel, the arc blocked, the toe finding no ground: the foot straddles a
            # convex ridge. Before any weight is on it, lift it and set it down further on
            s[State.replaced] = 1.0
            s[State.arc_blocked] = 0.0  # the landing that counts is the next one
            s[State.replace_t0] = t
            s[State.replace_x0] = pts[7, 0]
            s[State.replace_y0] = pts[7, 1]
            s[State.airborne_since] = math.inf
            s[State.phase] = SWING
            return
        # a re-placed foot straddling again: it rests on the edge
        _touchdown(t, s, th, not other_end and arc[Arc.sense] < 0 and s[State.replaced] > 0)
        return
    x, y, th_ref, xd, yd, thd, xdd, ydd, thdd = arc_reference(arc, t)
    lifted = ((s[State.sp_arc_toe] > 0 and not sp_toe)
              or (s[State.sp_arc_heel] > 0 and not sp_heel))
    if not lifted:
        s[State.sp_lift_t] = t
    rocking = t - s[State.sp_lift_t] > ROCK_DEBOUNCE_S  # a support sensor stayed off
    # the pivot lifted: the foot turns about something between its ends (a ridge), not its pivot
    if sw_heel if arc[Arc.sense] < 0 else sw_toe:
        s[State.pivot_t] = t
    pivot_lost = t - s[State.pivot_t] > ROCK_DEBOUNCE_S
    if t < arc[Arc.t_stop] and (abs(th_ref - th[6]) > ARC_BLOCK_RAD or rocking or pivot_lost
                                or abs(th_ref - arc[Arc.th6_0]) > ARC_MAX_RAD):
        arc_stop(arc, t)  # blocked: hold the pose reached (Case 2)
        s[State.arc_blocked] = 1.0
        x, y, th_ref, xd, yd, thd, xdd, ydd, thdd = arc_reference(arc, t)
    ref[0, 0], ref[0, 1], ref[0, 2] = x, y, th_ref
    ref[1, 0], ref[1, 1], ref[1, 2] = xd, yd, thd
    ref[2, 0], ref[2, 1], ref[2, 2] = xdd, ydd, thdd
    targets[Target.th6_d] = th_ref  # Eq. 17-18


@njit(cache=True, inline="always")
def _inclinometer(w, kin, mv, qd, perm, dt):
    """Gravity from the swing leg's torques; re-anchor α_s when it has settled."""
    s, incl = w.state, w.incl
    if int(s[State.tick]) % INCL_EVERY == 0:
        # the torque applied last tick and the acceleration it produced, from the encoders
        # (the commanded q̈ instead left a 0.1° bias: the DOB tracks it only approximately)
        support = int(s[State.support])
        dob = w.dob_state
        to_chain(dob[DobRow.tau], support, perm, w.sign, w.incl_tau)
        qdd_phys = w.incl_qdd_phys  # the velocity change over one tick
        for k in range(6):
            qdd_phys[k] = (qd[k] - dob[DobRow.qd_prev, k]) / w.dob_scal[DobScalar.dt]
        to_chain(qdd_phys, support, perm, w.sign, w.incl_qdd)
        err, scale = swing_gravity_error(kin, mv, w.incl_tau, w.incl_qdd,
                                         w.cfg[Cfg.armature_kgm2])
        n = incl.size
        if abs(scale - 1.0) < INCL_SCALE_TOL:
            k = int(s[State.incl_k])
            incl[k] = err
            s[State.incl_k] = (k + 1) % n
            s[State.incl_count] += 1
        else:
            s[State.incl_count] = 0  # the model does not explain the torques: start over
        if s[State.incl_count] >= n:
            if incl.max() - incl.min() < INCL_SPREAD_RAD:
                e = _pairwise_sum(incl) / n
                if abs(e) > REANCHOR_DEADBAND_RAD:
                    s[State.target_alpha] = s[State.alpha] + e
                    s[State.incl_count] = 0  # wait for a fresh window after the move
    # move α_s towards the target at a bounded rate (Eq. 20's rotation follows it)
    d = s[State.target_alpha] - s[State.alpha]
    step = REANCHOR_RATE_RAD_S * dt
    s[State.alpha] += min(max(d, -step), step)
    s[State.pending] = abs(s[State.target_alpha] - s[State.alpha])


@njit(cache=True)
def _replace_reference(tau, s, cfg, ref):
    """The swing tip's reference while a straddling foot is re-placed, ``tau`` into the move:
    from where it stood, half a step (D/2) along the support plane with a lift of
    ``REPLACE_LIFT_M`` (a smoothstep in x, a parabola in y, over ``REPLACE_S``), then the usual
    descent until a touch sensor fires. Writes ``ref`` and returns θ6^d (the sole along the
    support plane)."""
    alpha = s[State.alpha]
    moving = tau < REPLACE_S
    u = min(tau / REPLACE_S, 1.0)
    dx = 0.5 * cfg[Cfg.D_m]
    px = dx * (3 * u * u - 2 * u ** 3)
    vx = dx * 6 * u * (1 - u) / REPLACE_S if moving else 0.0
    ax = dx * (6 - 12 * u) / REPLACE_S ** 2 if moving else 0.0
    py = REPLACE_LIFT_M * 4 * u * (1 - u)
    vy = REPLACE_LIFT_M * 4 * (1 - 2 * u) / REPLACE_S if moving else 0.0
    ay = -8 * REPLACE_LIFT_M / REPLACE_S ** 2 if moving else 0.0
    if not moving:
        py -= cfg[Cfg.descend_m_s] * (tau - REPLACE_S)
        vy -= cfg[Cfg.descend_m_s]
    c, sn = math.cos(alpha), math.sin(alpha)  # along the support plane (Eq. 20's rotation)
    ref[0, 0] = s[State.replace_x0] + c * px - sn * py
    ref[0, 1] = s[State.replace_y0] + sn * px + c * py
    ref[1, 0] = c * vx - sn * vy
    ref[1, 1] = sn * vx + c * vy
    ref[2, 0] = c * ax - sn * ay
    ref[2, 1] = sn * ax + c * ay
    return alpha - 0.5 * math.pi


@njit(cache=True, inline="always")
def _touchdown(t, s, th, on_edge):
    """Both ends touch (or the arc gave up, ``on_edge`` if on a straddle): Eq. 19, then double
    support."""
    s[State.on_edge] = 1.0 if on_edge else 0.0
    s[State.heel_strike] = slope_from_foot_angle(th[6])
    s[State.t_land] = t
    s[State.phase] = DOUBLE
    s[State.t_phase] = t
    s[State.heel_alone_t] = t
