"""Policies from their command-line specs, and the job a benchmark worker runs.

    baseline              the hand-tuned gains (zero residual)
    constant:PATH         a fixed residual action from a JSON file (agents/constant.py)
    schedule:PATH         gains interpolated over what the controller knows (agents/schedule.py)
    PATH                  an SB3 PPO run folder or model .zip (agents/sb3.py)
    sweep:DIR             every trial of a gathered sweep (sweep.py): each trial's run folder
    teacher:PATH          a run whose actor reads the true conditions (agents/teacher.py): a
                          diagnostic only; evaluate.py refuses it

``run_job`` is what ``evaluate.py`` hands to its worker processes: it lives in an importable
module so that a ``spawn``/``forkserver`` worker can find it, and each worker loads each policy
itself, once (``load_policy`` is cached per process).
"""

from __future__ import annotations

import functools

from agents.baseline import BaselinePolicy
from agents.constant import ConstantPolicy
from agents.sb3 import PolicyError, SB3Policy
from agents.schedule import SchedulePolicy
from biped_slope_env.benchmark import EpisodeSpec, run_policy_episode

__all__ = ["load_policy", "policy_name", "run_job", "PolicyError", "expand_specs"]


def expand_specs(specs: list[str]) -> list[str]:
    """``sweep:DIR`` replaced by the run folders of its ``sweep.json`` (in its order)."""
    import json
    import pathlib

    out = []
    for spec in specs:
        if not spec.startswith("sweep:"):
            out.append(spec)
            continue
        table = pathlib.Path(spec.split(":", 1)[1]) / "sweep.json"
        try:
            out += [r["run_dir"] for r in json.loads(table.read_text())]
        except FileNotFoundError:
            raise PolicyError(f"{table}: no gathered sweep there (run sweep.py first)") from None
    return out


@functools.lru_cache(maxsize=64)
def load_policy(spec: str):
    """A policy from its command-line spec (cached per process)."""
    if spec == "baseline":
        return BaselinePolicy()
    if spec.startswith("constant:"):
        try:
            return ConstantPolicy.load(spec.split(":", 1)[1])
        except (FileNotFoundError, ValueError) as e:
            raise PolicyError(str(e)) from None
    if spec.startswith("schedule:"):
        try:
            return SchedulePolicy.load(spec.split(":", 1)[1])
        except (FileNotFoundError, ValueError) as e:
            raise PolicyError(str(e)) from None
    if spec.startswith("teacher:"):
        return SB3Policy(spec.split(":", 1)[1], teacher=True)
    return SB3Policy(spec)


def policy_name(spec: str) -> str:
    return load_policy(spec).name


def run_job(args: tuple[str, EpisodeSpec, bool, bool]) -> dict:
    """One scored episode: ``(policy spec, episode, record a series?, render a video?)``."""
    spec_str, episode, record, video = args
    policy = load_policy(spec_str)
    norm = getattr(policy, "normalize_obs", None)
    return run_policy_episode(policy, episode, normalize_obs=norm, record=record, video=video,
                              env_kwargs=getattr(policy, "env_kwargs", None),
                              env_wrapper=getattr(policy, "env_wrapper", None))
