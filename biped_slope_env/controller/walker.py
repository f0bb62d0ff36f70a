"""The paper's controller behind one interface: encoders, touch sensors and time in, torques out.

``Walker.step(t, q, qd, touch)`` runs one control tick (the compiled gait state machine of
``gait.py``) and returns the six joint torques, physical order. Everything the controller knows
comes through those arguments; it never sees the simulator. Its beliefs are readable between
ticks: the support leg, the phase, the support plane's estimate α_s, the COG and tip targets,
its tracking errors, and a ``StepRecord`` per landing (how the foot first touched, the estimate,
and which of the rules at the ground's changes fired).

One step: ``SWING`` (Eq. 2-3 rotated by α_s, Eq. 20; PD of Eq. 4; Eq. 5-12; the DOB), then on
an early toe or heel contact ``ARC`` (Eq. 13-18 about the touching point), then ``DOUBLE``
(both ends down: the estimate, Eq. 19, refined while the foot settles) until the roles swap.
``docs/controller.md`` explains the phases, what the robot senses where the ground changes and
what the controller does there, and where it departs from the paper.

This class allocates the workspace (``gait.WORKSPACE``), fills its configuration blocks by name
(``Const``, ``Cfg``, ``Gain``) from ``params``, and reads the controller's beliefs back from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import IntEnum

import numpy as np

from ..params import TUNABLE_GAINS, Gains, Params
from . import compile_notice, gait
from .command import Const
from .dob import DisturbanceObserver
from .gains import Gain, write_gains
from .gait import Cfg, State, gait_tick, start_step, workspace_views
from .kinematics import PERM, SIGN, ChainModel, ChainState, compute
from .nullspace import TH3_D, Target

__all__ = ["Walker", "Phase", "StepRecord"]

# the gains block's slots of params.TUNABLE_GAINS, in that order (Walker.set_tunable_gains)
_TUNABLE_SLOTS = np.array([Gain[name] for name in TUNABLE_GAINS])


class Phase(IntEnum):
    SETTLE = gait.SETTLE
    SWING = gait.SWING
    ARC = gait.ARC
    DOUBLE = gait.DOUBLE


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
    replaced: bool = False  # it first straddled a ridge, and was lifted and set down further on
    on_edge: bool = False  # ... and straddled again: it rested on the edge, the rear foot released
    rocked_back: bool = False  # double support ended early: the robot rocked back onto its heel


def _state(index: int, doc: str, kind=float):
    return property(lambda self: kind(self._s[index]), doc=doc)


class Walker:
    """The paper's controller. ``step(t, q, qd, touch)`` returns torques (physical order)."""

    def __init__(self, params: Params, model_mass_scale: float = 1.0,
                 dob_inertia_scale: float = 1.0) -> None:
        compile_notice()
        self.params = params
        self._scales = (model_mass_scale, dob_inertia_scale)
        self.model = ChainModel(params.robot, mass_scale=model_mass_scale)
        r, g, dt = params.robot, params.gait, params.sim.dt_s
        incl_n = max(1, int(round(gait.INCL_WINDOW_S / (gait.INCL_EVERY * dt))))
        self._ws = np.zeros(gait.workspace_size(incl_n))
        w = self._w = workspace_views(self._ws)  # the blocks by name (gait.WORKSPACE)
        self._s, self._ref, self._gains, self._targets = w.state, w.ref, w.gains, w.targets
        self.kin = ChainState(w.kin)
        self.dob = DisturbanceObserver(params.gains.dob_cutoff_rad_s, dt,
                                       np.array(r.torque_limits_nm * 2), w.dob_state, w.dob_scal)
        self._tau = self.dob.tau
        self.touch_threshold = r.touch_threshold_n
        w.sign[:] = SIGN
        w.model[:] = self.model.vec
        c = w.consts
        c[Const.sole_center_m] = self.model.sole_center_m
        c[Const.cog_step_m] = gait.COG_RATE_M_S * dt
        c[Const.armature_kgm2] = self.model.armature
        c[Const.foot_inertia_kgm2] = r.sole_mass_kg * r.L0_m**2
        c[Const.dob_inertia_scale] = dob_inertia_scale
        for name, value in (("settle_s", g.settle_s), ("double_s", g.double_support_s),
                            ("T_s", g.T_s), ("D_m", g.D_m), ("H_m", g.H_m),
                            ("descend_m_s", g.descend_speed_m_s), ("blend_s", g.blend_s),
                            ("toe_m", self.model.toe_m), ("heel_m", self.model.heel_m),
                            ("touch_n", r.touch_threshold_n),
                            ("armature_kgm2", self.model.armature),
                            ("debounce_ticks", max(1, round(r.touch_debounce_s / dt)))):
            w.cfg[Cfg[name]] = value
        self.set_gains(params.gains)
        self.reset(np.zeros(6), np.zeros(6))

    # --- copies: the workspace, the records and the gains; the views rebuilt over the copy ----
    def __getstate__(self) -> dict:
        return {"params": self.params, "scales": self._scales, "ws": self._ws.copy(),
                "records": self.records, "gains": self._gains_set}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["params"], *state["scales"])
        self._ws[:] = state["ws"]  # every belief and the observers' state, bit for bit
        self.records, self._gains_set = state["records"], state["gains"]

    # --- configuration ---------------------------------------------------------------------
    def set_gains(self, gains: Gains) -> None:
        """Gains in force from now on."""
        self._gains_set = gains
        write_gains(self._gains, gains)  # by name: gains.Gain
        self.dob.set_cutoff(gains.dob_cutoff_rad_s)

    def set_tunable_gains(self, values: np.ndarray) -> None:
        """The gains of ``params.TUNABLE_GAINS`` in force from now on, in that order (positive
        and finite: the env's decisions, once per decision period, with no ``Gains`` built)."""
        self._gains[_TUNABLE_SLOTS] = values

    @property
    def gains(self) -> Gains:
        """The gains in force."""
        return replace(self._gains_set, **{name: float(self._gains[slot])
                                           for name, slot in zip(TUNABLE_GAINS, _TUNABLE_SLOTS,
                                                                 strict=True)})

    def reset(self, q: np.ndarray, qd: np.ndarray, support: int = 1) -> None:
        """Start standing in double support on ground known to be flat (α_s = 0)."""
        s = self._s
        s[:] = 0.0
        self._w.touch[:] = 0.0
        s[State.support] = support
        s[State.phase] = gait.SETTLE
        self.records: list[StepRecord] = []
        self.dob.reset(qd)
        compute(self.model, self.kin, 0.0, q, qd, support)
        # COG-height target: the standing posture's height above the support plane
        t = self._targets
        t[Target.h0] = self.kin.cog[1]
        t[Target.sx_d] = self.kin.cog[0]
        t[Target.sy_d] = t[Target.h0]
        t[Target.th6_d] = self.kin.th[6]
        t[Target.h_drop] = 0.0
        start_step(0.0, s, self.kin.views, t)

    # --- the tick ---------------------------------------------------------------------------
    def step(self, t: float, q: np.ndarray, qd: np.ndarray, touch: np.ndarray,
             out: np.ndarray | None = None) -> np.ndarray:
        """Torques for this tick (physical order, N·m; see ``gait.gait_tick``).

        Returns a view of the observer's torques; ``out`` (6 floats, e.g. the actuators' input
        buffer) receives a copy as well.
        """
        tau = self._tau
        if gait_tick(t, q, qd, touch, self._ws, PERM, tau if out is None else out):
            self.record_landing()
        return tau

    def record_landing(self) -> None:
        """Append the landing the last tick reported (its ``rec_*`` state) to ``records``: a
        loop that runs ticks in compiled code (``fastloop``) calls this after a landing."""
        s = self._s
        self.records.append(StepRecord(
            step=int(s[State.rec_step]), t_land_s=float(s[State.rec_t_land]),
            first_contact=gait.FIRST_CONTACT[int(s[State.rec_first])],
            heel_strike_deg=math.degrees(s[State.rec_heel_strike]),
            estimate_deg=math.degrees(s[State.rec_est]), support=int(s[State.rec_support]),
            arc_blocked=bool(s[State.rec_blocked]), replaced=bool(s[State.rec_replaced]),
            on_edge=bool(s[State.rec_on_edge]), rocked_back=bool(s[State.rec_rocked_back])))

    # --- what the controller believes (read from its state) ---------------------------------
    support = _state(State.support, "support leg (0 left, 1 right)", int)
    alpha = _state(State.alpha, "support plane inclination estimate α_s [rad]")
    sx_d = property(lambda self: float(self._targets[Target.sx_d]), doc="COG x target [m]")
    sy_d = property(lambda self: float(self._targets[Target.sy_d]), doc="COG y target [m]")

    @property
    def mechanical_work_j(self) -> float:
        """Σ_j |τ_j q̇_j| dt of the torques applied since ``reset`` [J]."""
        return self.dob.work

    @property
    def phase(self) -> Phase:
        return Phase(int(self._s[State.phase]))

    @property
    def swing(self) -> int:
        return 1 - self.support

    @property
    def slope_estimate_deg(self) -> float:
        """The support plane's inclination as the controller believes it [deg]."""
        return math.degrees(self._s[State.alpha])

    @property
    def tip_reference(self) -> np.ndarray:
        """Task reference rows x, ẋ, ẍ of (tip x, tip y [m], θ6 [rad]) (valid in single support)."""
        return self._ref

    @property
    def swing_clock(self) -> float:
        """Time into the current swing, pauses excluded, as a fraction of T (0 outside swing)."""
        s = self._s
        if int(s[State.phase]) in (gait.SWING, gait.ARC):
            return float((s[State.t_prev] - s[State.t_step] - s[State.paused_s])
                         / self.params.gait.T_s)
        return 0.0

    def tracking_errors(self) -> tuple[float, float, float, float, float, float]:
        """The controller's own errors: tip x, tip y [m], COG x, COG y [m], θ3, θ6 [rad].

        Tip and foot-angle errors are zero outside single support (no tip reference then).
        """
        k, ref, tg = self.kin, self._ref, self._targets
        moving = int(self._s[State.phase]) in (gait.SWING, gait.ARC)
        ex = ref[0, 0] - k.pts[7, 0] if moving else 0.0
        ey = ref[0, 1] - k.pts[7, 1] if moving else 0.0
        e6 = tg[Target.th6_d] - k.th[6] if moving else 0.0
        return (float(ex), float(ey), float(tg[Target.sx_d] - k.cog[0]),
                float(tg[Target.sy_d] - k.cog[1]), float(TH3_D - k.th[3]), float(e6))
