"""Disturbance observer per joint: makes the joint-acceleration command hold.

Per physical joint j (backward-Euler discretisation of a first-order low-pass with cutoff g):

    τ_j      = J_n,j q̈_cmd,j + τ̂_dis,j                       (saturated at the motor limit)
    τ̂_dis,j ← τ̂_dis,j + a (τ_applied,j - J_n,j q̈_j - τ̂_dis,j),   a = g dt / (1 + g dt)

with q̈_j the encoder velocity's difference over one tick. The nominal inertia J_n is the motor
armature plus the diagonal of the controller's fixed-base link-mass inertia, recomputed each
tick. It must not be much larger than the real inertia (the disturbance pole sits at
g J_n / J and leaves the sampled loop's stable region).

Measured, and changed from the design note: switching the support ankle's J_n down to the
foot's own inertia whenever a support touch sensor went off made a limit cycle (the support
foot rocked toe-heel every 0.1 s with the ankle torque at its limit, sensors off 91% of single
support). With J_n kept at the chain's value the sensors are off 3% of the time (lift-off).
In double support, where the rear foot does unload, the support ankle's J_n is the armature
plus the foot alone for the whole phase (switched by the gait phase, not by a sensor): that
removed the ±40 N·m chatter of the rear ankle (saturated ticks 4.8% -> see the README).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .layout import fields

__all__ = ["DisturbanceObserver", "dob_step", "DobRow", "DobScalar", "DOB_STATE_SHAPE"]


# the observers' state: one row of six joints (physical order) per field
DobRow = fields("DobRow", (
    "qd_prev",  # encoder velocity of last tick [rad/s]
    "limit",  # torque limit [N·m]
    "tau_hat",  # disturbance estimate τ̂ [N·m]
    "tau",  # torque applied last tick [N·m]
))
DOB_STATE_SHAPE = (len(DobRow), 6)
# their scalars
DobScalar = fields("DobScalar", (
    "lowpass",  # a = g dt / (1 + g dt), the low-pass filter's coefficient
    "dt",  # control tick [s]
    "work",  # Σ_j |τ_j q̇_j| dt since reset [J]
))


@njit(cache=True)
def dob_step(qdd_cmd, qd, state, Jn, scal):
    """One tick of all six observers (physical order); writes the torques to ``state[TAU]``.

    ``state`` has the rows of ``DobRow``, ``scal`` the entries of ``DobScalar``; ``work``
    accumulates the mechanical work of last tick's torques.
    """
    a, dt = scal[DobScalar.lowpass], scal[DobScalar.dt]
    tau = state[DobRow.tau]
    tau_hat = state[DobRow.tau_hat]
    qd_prev = state[DobRow.qd_prev]
    limit = state[DobRow.limit]
    for j in range(6):
        scal[DobScalar.work] += abs(tau[j] * qd[j]) * dt
        qdd_meas = (qd[j] - qd_prev[j]) / dt
        # the observer sees the torque that was really applied last tick (after saturation)
        tau_hat[j] += a * (tau[j] - Jn[j] * qdd_meas - tau_hat[j])
        t = Jn[j] * qdd_cmd[j] + tau_hat[j]
        lim = limit[j]
        if t > lim:
            t = lim
        elif t < -lim:
            t = -lim
        tau[j] = t
        qd_prev[j] = qd[j]


class DisturbanceObserver:
    """State of the six observers (``dob_step`` advances it; the walker calls it through
    ``command.joint_command``, which writes the torques to ``tau``, physical order)."""

    def __init__(self, cutoff_rad_s: float, dt_s: float, limits_nm: np.ndarray,
                 state: np.ndarray | None = None, scal: np.ndarray | None = None) -> None:
        # ``state`` (DOB_STATE_SHAPE) and ``scal`` (len(DobScalar)) may be views into a larger
        # workspace (gait.py)
        self.state = np.zeros(DOB_STATE_SHAPE) if state is None else state
        self.scal = np.zeros(len(DobScalar)) if scal is None else scal
        self.scal[:] = 0.0
        self.scal[DobScalar.dt] = dt_s
        self.qd_prev = self.state[DobRow.qd_prev]  # encoder velocities of last tick [rad/s]
        self.limits = self.state[DobRow.limit]  # torque limits [N·m]
        self.tau_hat = self.state[DobRow.tau_hat]  # disturbance estimate [N·m]
        self.tau = self.state[DobRow.tau]  # last applied torque [N·m]
        self.limits[:] = limits_nm
        self.dt = dt_s
        self.set_cutoff(cutoff_rad_s)

    @property
    def work(self) -> float:
        """Σ |τ q̇| dt since reset [J]."""
        return float(self.scal[DobScalar.work])

    def reset(self, qd: np.ndarray, tau_hat: np.ndarray | None = None) -> None:
        self.qd_prev[:] = qd
        self.tau_hat[:] = 0.0 if tau_hat is None else tau_hat
        self.tau[:] = self.tau_hat
        self.scal[DobScalar.work] = 0.0

    def set_cutoff(self, cutoff_rad_s: float) -> None:
        self.scal[DobScalar.lowpass] = cutoff_rad_s * self.dt / (1.0 + cutoff_rad_s * self.dt)
