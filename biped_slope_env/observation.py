"""What the policy observes: the layout of ``BipedSlope-v0``'s observation, and its writer.

Only what the robot knows goes in: encoders, touch sensors, the gait state, the controller's
own estimates and tracking errors, and the gains in force. Never the true slope or any other
world state of the simulator. The layout is declared once, as ``(name, length)`` fields laid
end to end; the structures, sizes and slices are derived from it, and ``write`` fills each
field by name. Two optional tails follow the base fields: what the controller itself knows
(``controller_obs``) and what the last gait step taught it (``step_obs``).
"""

from __future__ import annotations

import math
import re

import numpy as np

from .conditions import CONDITIONS
from .params import TUNABLE_GAINS

__all__ = ["OBSERVATION_FIELDS", "CONTROLLER_OBSERVATION_FIELDS", "STEP_OBSERVATION_FIELDS",
           "OBSERVATION_STRUCTURE", "CONTROLLER_OBSERVATION_STRUCTURE",
           "STEP_OBSERVATION_STRUCTURE", "OBS_SIZE", "CONTROLLER_OBS_SIZE", "STEP_OBS_SIZE",
           "OBSERVATION_BOUNDS", "observation_field", "observation_size", "observation_bounds",
           "field_table", "StepSummary", "write"]


def _layout(fields: tuple[tuple[str, int], ...], start: int = 0) -> dict[str, tuple[int, int]]:
    """name -> (first index, length) of fields laid end to end from ``start``."""
    out, i = {}, start
    for name, n in fields:
        out[name] = (i, n)
        i += n
    return out


OBSERVATION_FIELDS = (
    ("joint_angles_rad", 6),  # encoders, physical order L hip, knee, ankle, R hip, knee, ankle
    ("joint_velocities_rad_s", 6),  # their velocities, the same order
    ("touch", 4),  # 1.0 when on: L toe, L heel, R toe, R heel
    ("support_leg", 1),  # 0 left, 1 right
    ("phase", 4),  # one-hot: settle, swing, arc (toe/heel contact), double support
    ("swing_clock", 1),  # time into the swing / T
    ("slope_estimate_rad", 1),  # the controller's estimate of the support plane
    ("tip_error_m", 2),  # swing-tip reference - response (x, y), controller's frame
    ("cog_error_m", 2),  # COG target - response (x, y)
    ("torso_error_rad", 1),  # torso angle error θ3^d - θ3
    ("foot_error_rad", 1),  # swing-foot angle error θ6^d - θ6
    ("gains_log_ratio", len(TUNABLE_GAINS)),  # log_r(gain / hand-tuned) in force (= last action)
)
OBSERVATION_STRUCTURE = _layout(OBSERVATION_FIELDS)
OBS_SIZE = sum(n for _, n in OBSERVATION_FIELDS)
# controller_obs=True: what the controller itself knows beyond that
CONTROLLER_OBSERVATION_FIELDS = (
    ("step_period_s", 1),  # the controller's own gait period T [s]
    ("dob_disturbance", 6),  # the DOB's disturbance estimates / torque limits
)
CONTROLLER_OBSERVATION_STRUCTURE = _layout(CONTROLLER_OBSERVATION_FIELDS, OBS_SIZE)
CONTROLLER_OBS_SIZE = OBS_SIZE + sum(n for _, n in CONTROLLER_OBSERVATION_FIELDS)
# step_obs=True (needs controller_obs): what the controller learned over its last step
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
_SLICES = {name: slice(i, i + n) for name, (i, n) in
           (OBSERVATION_STRUCTURE | CONTROLLER_OBSERVATION_STRUCTURE
            | STEP_OBSERVATION_STRUCTURE).items()}
_CONTACTS = ("flat", "toe", "heel")
_LAYOUTS = OBSERVATION_STRUCTURE | CONTROLLER_OBSERVATION_STRUCTURE | STEP_OBSERVATION_STRUCTURE
_TURN = 2.0 * math.pi
# every field's bounds (low, high): the observation space's, and ``write`` clips to them. Where
# the quantity is bounded by what it is (flags, one-hots, ratios, the gait period's allowed
# range, angles of a plane) that bound; where only the walk bounds it (the hinges have no stops,
# the velocities and the DOB's estimates no hard limit), a bound far beyond what any walk
# reaches before it falls (on random gains over the training distribution the joints stay within
# 2.4 rad, their velocities within 10 rad/s, the DOB's estimates within 3.5 torque limits)
OBSERVATION_BOUNDS = {
    "joint_angles_rad": (-_TURN, _TURN),  # a full turn either way
    "joint_velocities_rad_s": (-50.0, 50.0),
    "touch": (0.0, 1.0),
    "support_leg": (0.0, 1.0),
    "phase": (0.0, 1.0),
    "swing_clock": (0.0, 10.0),  # a swing held for ten gait periods ends the episode's time
    "slope_estimate_rad": (-0.5 * math.pi, 0.5 * math.pi),  # a plane's inclination
    "tip_error_m": (-1.0, 1.0),  # twice the leg's length
    "cog_error_m": (-1.0, 1.0),
    "torso_error_rad": (-math.pi, math.pi),
    "foot_error_rad": (-math.pi, math.pi),
    "gains_log_ratio": (-1.0, 1.0),  # the action's range
    "step_period_s": CONDITIONS["step_period_s"][:2],  # the condition's allowed range
    "dob_disturbance": (-20.0, 20.0),
    "last_contact": (0.0, 1.0),
    "last_arc_blocked": (0.0, 1.0),
    "last_replaced": (0.0, 1.0),
    "estimate_change_rad": (-math.pi, math.pi),
    "step_torso_rms_rad": (0.0, math.pi),
    "step_cog_rms_m": (0.0, 1.0),
    "step_dob_mean": (-20.0, 20.0),
    "course_progress": (0.0, 2.0),  # steps landed / course steps (the course ends at 1)
}
_ALL_FIELDS = OBSERVATION_FIELDS + CONTROLLER_OBSERVATION_FIELDS + STEP_OBSERVATION_FIELDS
assert list(OBSERVATION_BOUNDS) == [name for name, _ in _ALL_FIELDS], "a field without bounds"
_LOW = np.concatenate([np.full(n, OBSERVATION_BOUNDS[name][0]) for name, n in _ALL_FIELDS])
_HIGH = np.concatenate([np.full(n, OBSERVATION_BOUNDS[name][1]) for name, n in _ALL_FIELDS])
_LOW_32, _HIGH_32 = _LOW.astype(np.float32), _HIGH.astype(np.float32)  # what write clips to
# the base fields' slices, looked up once (write runs once per decision)
_Q, _QD, _TOUCH, _SUPPORT, _PHASE, _CLOCK, _ALPHA, _GAINS = (_SLICES[name] for name in (
    "joint_angles_rad", "joint_velocities_rad_s", "touch", "support_leg", "phase",
    "swing_clock", "slope_estimate_rad", "gains_log_ratio"))
_PHASE_0 = _PHASE.start
# tracking_errors() fills these six in its order, laid end to end
_ERRORS = slice(_SLICES["tip_error_m"].start, _SLICES["foot_error_rad"].stop)
assert [n for n, _ in OBSERVATION_FIELDS[7:11]] == ["tip_error_m", "cog_error_m",
                                                     "torso_error_rad", "foot_error_rad"]
assert _ERRORS.stop - _ERRORS.start == 6


def _bound_text(v: float) -> str:
    for k, name in ((2, "2π"), (1, "π"), (0.5, "π/2")):
        if abs(abs(v) - k * math.pi) < 1e-12:
            return ("-" if v < 0 else "") + name
    return f"{v:g}"


def field_table(tuple_name: str, indent: str = "") -> str:
    """A Markdown table of one declared field tuple (``OBSERVATION_FIELDS``, ...): each
    field's indices, name, what it is (the comment beside it in this module) and bounds."""
    import inspect
    import sys

    fields = getattr(sys.modules[__name__], tuple_name)
    block = inspect.getsource(sys.modules[__name__]).split(f"\n{tuple_name} = (", 1)[1]
    block = block.split("\n)", 1)[0]
    notes = {m.group(1): m.group(2).strip()
             for m in re.finditer(r'\("(\w+)", [^#\n]*\),\s*#\s*(.*)', block)}
    rows = ["| indices | field | what | bounds |", "|---|---|---|---|"]
    for name, _ in fields:
        i, n = _LAYOUTS[name]
        lo, hi = OBSERVATION_BOUNDS[name]
        rows.append(f"| {i if n == 1 else f'{i}-{i + n - 1}'} | `{name}` | "
                    f"{notes.get(name, '')} | [{_bound_text(lo)}, {_bound_text(hi)}] |")
    return "\n".join(indent + r for r in rows)


def observation_field(obs: np.ndarray, name: str) -> np.ndarray:
    """One named field of an observation (any of the three structures)."""
    return obs[..., _SLICES[name]]


def observation_size(controller_obs: bool, step_obs: bool) -> int:
    return STEP_OBS_SIZE if step_obs else CONTROLLER_OBS_SIZE if controller_obs else OBS_SIZE


def observation_bounds(controller_obs: bool, step_obs: bool) -> tuple[np.ndarray, np.ndarray]:
    """The observation space's low and high (float32) for these settings."""
    n = observation_size(controller_obs, step_obs)
    return _LOW[:n].astype(np.float32), _HIGH[:n].astype(np.float32)


class StepSummary:
    """Sums over the current gait step for ``step_obs``; at a landing they become the last
    step's, and the slope estimate's change at that landing is kept."""

    def __init__(self) -> None:
        self.current = np.zeros(9)  # n, Σ torso², Σ |COG|², Σ dob (6)
        self.last = np.zeros(9)
        self.steps = 0
        self.alpha_prev = self.alpha_change = 0.0

    def add(self, walker, errors) -> None:
        """One decision period's end state (``errors``: ``walker.tracking_errors()``)."""
        acc = self.current
        acc[0] += 1.0
        acc[1] += errors[4] * errors[4]
        acc[2] += errors[2] * errors[2] + errors[3] * errors[3]
        acc[3:9] += walker.dob.tau_hat / walker.dob.limits
        if len(walker.records) > self.steps:
            self.steps = len(walker.records)
            self.last[:] = acc
            acc[:] = 0.0
            self.alpha_change = walker.alpha - self.alpha_prev
            self.alpha_prev = walker.alpha


def write(o: np.ndarray, sim, action: np.ndarray, controller_obs: bool,
          summary: StepSummary | None, course_steps: int) -> np.ndarray:
    """Fill ``o`` from what the robot senses and its controller believes; return a copy.

    ``sim`` is the running ``simulation.Simulation`` (its sensors as the controller read them, noise
    included), ``action`` the residual in force; ``summary`` is given for ``step_obs``.
    """
    w, f = sim.walker, _SLICES
    q, qd, touch = sim.sensor_readings()
    o[_Q] = q
    o[_QD] = qd
    o[_TOUCH] = touch > w.touch_threshold
    o[_SUPPORT] = w.support
    o[_PHASE] = 0.0
    o[_PHASE_0 + int(w.phase)] = 1.0
    o[_CLOCK] = w.swing_clock
    o[_ALPHA] = w.alpha
    o[_ERRORS] = w.tracking_errors()  # tip x, y; COG x, y; torso; foot: the fields' order
    o[_GAINS] = action
    if controller_obs:
        o[f["step_period_s"]] = w.params.gait.T_s
        o[f["dob_disturbance"]] = w.dob.tau_hat / w.dob.limits
    if summary is not None:
        last, n = summary.last, max(summary.last[0], 1.0)
        rec = w.records[-1] if w.records else None
        contact = o[f["last_contact"]]
        contact[:] = 0.0
        if rec is not None:
            contact[_CONTACTS.index(rec.first_contact)] = 1.0
        o[f["last_arc_blocked"]] = float(rec.arc_blocked) if rec else 0.0
        o[f["last_replaced"]] = float(rec.replaced) if rec else 0.0
        o[f["estimate_change_rad"]] = summary.alpha_change
        o[f["step_torso_rms_rad"]] = math.sqrt(last[1] / n)
        o[f["step_cog_rms_m"]] = math.sqrt(last[2] / n)
        o[f["step_dob_mean"]] = last[3:9] / n
        o[f["course_progress"]] = len(w.records) / course_steps
    if not np.all(np.isfinite(o)):
        np.nan_to_num(o, copy=False, nan=0.0, posinf=0.0, neginf=0.0)
    n = o.size
    np.clip(o, _LOW_32[:n], _HIGH_32[:n], out=o)
    return o.copy()
