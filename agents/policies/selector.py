"""A selector: for each context the controller knows at a decision, one of the gain sets we have.

The context is the controller's gait period T, binned by the benchmark's T bands, and its load
estimate (a ``LoadEstimator`` in the file, as a contextual schedule carries one), light or
heavy either side of ``load_edge_kg``. Each bin names a policy spec (``baseline``,
``constant:PATH`` or ``schedule:PATH``), whose action the selector gives in that bin::

    {"kind": "selector", "t_edges_s": [1.6, 2.3], "load_edge_kg": 1.75,
     "choices": [["constant:...", "schedule:..."], ...],   # per T bin: light, heavy
     "load_estimator": {"weights": [...]}}

It is what a practitioner builds without learning, from the gain sets already searched: a
lookup over context. ``agents.search.selector`` chooses it on train-role draws.
"""

from __future__ import annotations

import json
import os
import pathlib

import numpy as np

from .schedule import LoadEstimator

__all__ = ["SelectorPolicy"]


class SelectorPolicy:
    """One of several policies per context bin (module docstring)."""

    def __init__(self, t_edges_s, load_edge_kg: float, choices, load_estimator, load_policy,
                 name: str = "selector") -> None:
        """``load_policy`` turns a spec into a policy (``agents.policies.load_policy``)."""
        self.t_edges = np.asarray(t_edges_s, dtype=float)
        if self.t_edges.ndim != 1 or not np.all(np.diff(self.t_edges) > 0):
            raise ValueError(f"t_edges_s = {t_edges_s!r}: increasing numbers")
        self.load_edge = float(load_edge_kg)
        self.choices = [list(row) for row in choices]
        if len(self.choices) != len(self.t_edges) + 1 or any(len(r) != 2 for r in self.choices):
            raise ValueError(f"a selector over {len(self.t_edges) + 1} T bins needs that many "
                             "rows of two specs (light, heavy)")
        self.policies = [[load_policy(spec) for spec in row] for row in self.choices]
        self.estimator = LoadEstimator(load_estimator)
        # the union of what its choices observe: T, the DOB's estimates, a decision per step
        self.env_kwargs = {"controller_obs": True, "step_obs": True, "decision": "step"}
        self.name = name
        self.files = ()

    @classmethod
    def load(cls, path: str | os.PathLike, load_policy) -> SelectorPolicy:
        path = pathlib.Path(path)
        try:
            data = json.loads(path.read_text())
            policy = cls(data["t_edges_s"], data["load_edge_kg"], data["choices"],
                         data["load_estimator"]["weights"], load_policy,
                         name=f"selector:{path.stem}")
        except FileNotFoundError:
            raise FileNotFoundError(f"{path}: no such selector file") from None
        except (json.JSONDecodeError, KeyError, TypeError) as e:
            raise ValueError(f"{path}: not a selector file ({e!r})") from None
        policy.files = (path, *(f for row in policy.policies for p in row for f in p.files))
        return policy

    def choice(self, observation):
        """The policy in force for one observation."""
        from biped_slope_env.observation import observation_field

        t = float(observation_field(observation, "step_period_s")[0])
        heavy = self.estimator(observation) >= self.load_edge
        return self.policies[int(np.searchsorted(self.t_edges, t, side="right"))][int(heavy)]

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        if obs.ndim == 2:
            return np.stack([self.predict(o)[0] for o in obs]), state
        return self.choice(obs).predict(obs)[0], state
