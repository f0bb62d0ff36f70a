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

__all__ = ["DisturbanceObserver", "dob_step"]


# rows of the observers' state array, and entries of their scalar array
QD_PREV, LIMIT, TAU_HAT, TAU = 0, 1, 2, 3
ALPHA, DT, WORK = 0, 1, 2


@njit(cache=True)
def dob_step(qdd_cmd, qd, state, Jn, scal):
    """One tick of all six observers (physical order); writes the torques to ``state[TAU]``.

    ``state`` rows: encoder velocity of last tick, torque limit, disturbance estimate τ̂, the
    torque applied last tick; ``scal`` = (a, dt, work). ``work`` accumulates the mechanical
    work of last tick's torques, Σ_j |τ_j q̇_j| dt [J].
    """
    a, dt = scal[ALPHA], scal[DT]
    tau = state[TAU]
    tau_hat = state[TAU_HAT]
    for j in range(6):
        scal[WORK] += abs(tau[j] * qd[j]) * dt
        qdd_meas = (qd[j] - state[QD_PREV, j]) / dt
        # the observer sees the torque that was really applied last tick (after saturation)
        tau_hat[j] += a * (tau[j] - Jn[j] * qdd_meas - tau_hat[j])
        t = Jn[j] * qdd_cmd[j] + tau_hat[j]
        lim = state[LIMIT, j]
        if t > lim:
            t = lim
        elif t < -lim:
            t = -lim
        tau[j] = t
        state[QD_PREV, j] = qd[j]


class DisturbanceObserver:
    """State of the six observers (``dob_step`` advances it; the walker calls it through
    ``command.joint_command``, which writes the torques to ``tau``, physical order)."""

    def __init__(self, cutoff_rad_s: float, dt_s: float, limits_nm: np.ndarray,
                 state: np.ndarray | None = None, scal: np.ndarray | None = None) -> None:
        # ``state`` (4 × 6) and ``scal`` (3) may be views into a larger workspace (gait.py)
        self.state = np.zeros((4, 6)) if state is None else state
        self.scal = np.zeros(3) if scal is None else scal
        self.scal[:] = (0.0, dt_s, 0.0)
        self.qd_prev = self.state[QD_PREV]  # encoder velocities of last tick [rad/s]
        self.limits = self.state[LIMIT]  # torque limits [N·m]
        self.tau_hat = self.state[TAU_HAT]  # disturbance estimate [N·m]
        self.tau = self.state[TAU]  # last applied torque [N·m]
        self.limits[:] = limits_nm
        self.dt = dt_s
        self.set_cutoff(cutoff_rad_s)

    @property
    def alpha(self) -> float:
        return float(self.scal[ALPHA])

    @property
    def work(self) -> float:
        """Σ |τ q̇| dt since reset [J]."""
        return float(self.scal[WORK])

    def reset(self, qd: np.ndarray, tau_hat: np.ndarray | None = None) -> None:
        self.qd_prev[:] = qd
        self.tau_hat[:] = 0.0 if tau_hat is None else tau_hat
        self.tau[:] = self.tau_hat
        self.scal[WORK] = 0.0

    def set_cutoff(self, cutoff_rad_s: float) -> None:
        self.scal[ALPHA] = cutoff_rad_s * self.dt / (1.0 + cutoff_rad_s * self.dt)
