"""Gain schedules: the classical answer to varying conditions, as a policy.

A schedule interpolates the residual action (the env's six gain exponents) over what the
controller itself knows, read from the observation with ``controller_obs=True``:

- ``step_period_s``: its gait period T [s];
- ``slope_estimate_deg``: its own estimate of the support plane (Eq. 19-20) [deg];
- ``dob_disturbance[i]``: the DOB's disturbance estimate of joint ``i`` (physical order) over
  its torque limit, which carries the load of a payload or a slope;
- ``load_estimate_kg``: the payload as the DOB's estimates over the last gait step read it (a
  linear readout, ``LoadEstimator``, calibrated once on training draws and stored in the
  schedule file as ``load_estimator``; it needs the step observations, ``step_obs``).

The table is a small JSON file, one axis per input (sorted, at least two points each) and one
action per grid point, in C order (the last input varies fastest)::

    {"inputs": ["step_period_s"],
     "grid": [[1.99, 2.0]],
     "actions": [[0.81, -0.77, -0.23, 0.42, 0.54, -0.05], [0, 0, 0, 0, 0, 0]],
     "note": "the best constant below T = 2 s, the hand-tuned gains above"}

Between grid points the action is interpolated linearly in each input; beyond the grid the
nearest edge holds (no extrapolation). ``evaluate.py --policy schedule:PATH`` runs it through
the same path as every other policy.
"""

from __future__ import annotations

import json
import os
import pathlib
import re

import numpy as np

__all__ = ["SchedulePolicy", "SCHEDULE_INPUTS", "write_schedule", "LoadEstimator"]

SCHEDULE_INPUTS = ("step_period_s", "slope_estimate_deg", "dob_disturbance[0..5]",
                   "load_estimate_kg")
_DOB = re.compile(r"^dob_disturbance\[([0-5])\]$")


class LoadEstimator:
    """The payload [kg] from what the controller knows at a landing: a linear readout of the
    DOB's estimates averaged over the step just walked (the leg that supported it, then the
    other, hip-knee-ankle), its gait period and its slope estimate (``FEATURES``)."""

    FEATURES = ("support_hip", "support_knee", "support_ankle", "swing_hip", "swing_knee",
                "swing_ankle", "step_period_s", "slope_estimate_rad", "one")

    def __init__(self, weights) -> None:
        w = np.asarray(weights, dtype=float)
        if w.shape != (len(self.FEATURES),) or not np.all(np.isfinite(w)):
            raise ValueError(f"a load estimator needs {len(self.FEATURES)} finite weights "
                             f"({', '.join(self.FEATURES)}), got {weights!r}")
        self.weights = w

    @classmethod
    def features(cls, obs) -> np.ndarray:
        from biped_slope_env.observation import observation_field

        dob = observation_field(obs, "step_dob_mean")
        last = 1 - int(observation_field(obs, "support_leg")[0])  # it supported the last step
        other = 1 - last
        return np.array([*dob[3 * last:3 * last + 3], *dob[3 * other:3 * other + 3],
                         float(observation_field(obs, "step_period_s")[0]),
                         float(observation_field(obs, "slope_estimate_rad")[0]), 1.0])

    def __call__(self, obs) -> float:
        return float(self.features(obs) @ self.weights)


def _reader(name: str, estimator: LoadEstimator | None = None):
    """A function of one observation giving the input ``name`` (``ValueError`` if unknown)."""
    from biped_slope_env.env import observation_field

    if name == "load_estimate_kg":
        if estimator is None:
            raise ValueError("schedule input 'load_estimate_kg' needs the file's "
                             "load_estimator (its weights)")
        return estimator
    if name == "step_period_s":
        return lambda o: float(observation_field(o, "step_period_s")[0])
    if name == "slope_estimate_deg":
        return lambda o: float(np.degrees(observation_field(o, "slope_estimate_rad")[0]))
    m = _DOB.match(name)
    if m:
        i = int(m.group(1))
        return lambda o: float(observation_field(o, "dob_disturbance")[i])
    raise ValueError(f"unknown schedule input {name!r}: one of {', '.join(SCHEDULE_INPUTS)}")


class SchedulePolicy:
    """Actions interpolated over the controller's own knowledge (module docstring)."""

    def __init__(self, inputs, grid, actions, name: str = "schedule",
                 load_estimator=None) -> None:
        inputs = list(inputs)
        if not inputs:
            raise ValueError("a schedule needs at least one input")
        self.inputs = inputs
        self.load_estimator = None if load_estimator is None else LoadEstimator(load_estimator)
        self._read = [_reader(n, self.load_estimator) for n in inputs]
        # what it observes: the controller's own knowledge; the load, after each step
        self.env_kwargs = {"controller_obs": True}
        if "load_estimate_kg" in inputs:
            self.env_kwargs.update(step_obs=True, decision="step")
        if len(grid) != len(inputs):
            raise ValueError(f"{len(inputs)} inputs but {len(grid)} grid axes")
        self.grid = [np.asarray(g, dtype=float) for g in grid]
        for n, g in zip(inputs, self.grid, strict=True):
            if g.ndim != 1 or len(g) < 2 or not np.all(np.diff(g) > 0) or \
                    not np.all(np.isfinite(g)):
                raise ValueError(f"grid of {n!r} must be at least two increasing finite numbers")
        shape = tuple(len(g) for g in self.grid)
        a = np.asarray(actions, dtype=float)
        if a.shape != (int(np.prod(shape)), 6) or not np.all(np.isfinite(a)):
            raise ValueError(f"a schedule over a {'x'.join(map(str, shape))} grid needs "
                             f"{int(np.prod(shape))} actions of 6 finite numbers, got shape "
                             f"{a.shape}")
        self.actions = np.clip(a, -1.0, 1.0).reshape(*shape, 6)
        self.name = name
        self.files = ()  # the files that define it (``load`` sets its JSON file)

    @classmethod
    def load(cls, path: str | os.PathLike) -> SchedulePolicy:
        path = pathlib.Path(path)
        try:
            data = json.loads(path.read_text())
            policy = cls(data["inputs"], data["grid"], data["actions"],
                         name=f"schedule:{path.stem}",
                         load_estimator=(data.get("load_estimator") or {}).get("weights"))
            policy.files = (path,)
            return policy
        except FileNotFoundError:
            raise FileNotFoundError(f"{path}: no such schedule file") from None
        except (json.JSONDecodeError, KeyError, TypeError) as e:
            raise ValueError(f"{path}: not a schedule file ({e!r}); expected "
                             '{"inputs": [...], "grid": [[...], ...], "actions": [[6], ...]}'
                             ) from None

    def action_at(self, values) -> np.ndarray:
        """The interpolated action at one point of the inputs (clamped to the grid)."""
        out = self.actions
        for g, v in zip(self.grid, values, strict=True):
            v = min(max(float(v), g[0]), g[-1])
            i = int(np.clip(np.searchsorted(g, v, side="right") - 1, 0, len(g) - 2))
            u = (v - g[i]) / (g[i + 1] - g[i])
            out = (1.0 - u) * out[i] + u * out[i + 1]
        return out.astype(np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        if obs.ndim == 2:
            return np.stack([self.predict(o)[0] for o in obs]), state
        return self.action_at([r(obs) for r in self._read]), state


def write_schedule(path: str | os.PathLike, inputs, grid, actions, **extra) -> None:
    """Write a schedule file (checked by loading it back first); ``load_estimator``, if the
    inputs need it, is one of the ``extra`` entries (``{"weights": [...], ...}``)."""
    from biped_slope_env.fileio import atomic_write_text

    SchedulePolicy(inputs, grid, actions,
                   load_estimator=(extra.get("load_estimator") or {}).get("weights"))
    data = {"inputs": list(inputs), "grid": [list(map(float, g)) for g in grid],
            "actions": np.asarray(actions, dtype=float).reshape(-1, 6).tolist(), **extra}
    atomic_write_text(pathlib.Path(path), json.dumps(data, indent=2) + "\n")
