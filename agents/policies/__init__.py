"""Policies the benchmark walks, from their command-line specs, and the job a worker runs.

    baseline              the hand-tuned gains (zero residual)
    constant:PATH         a fixed residual action from a JSON file (``constant.py``)
    schedule:PATH         gains interpolated over what the controller knows (``schedule.py``)
    PATH                  an SB3 run folder or model .zip (``sb3.py``)
    sweep:DIR             every trial of a gathered sweep (sweep.py): each trial's run folder

Every policy has an SB3-style ``predict(obs, state, episode_start, deterministic)``. ``run_job``
is what ``evaluate.py`` hands to its workers (local processes or Ray tasks): it lives in an
importable module so that a worker can find it, and each worker loads each policy once
(``load_policy`` is cached per process).
"""

from __future__ import annotations

import functools
import hashlib
import json
import pathlib

from biped_slope_env.benchmark import EpisodeSpec, run_policy_episode

from .baseline import BaselinePolicy
from .constant import ConstantPolicy
from .gains import load_gains
from .sb3 import PolicyError, SB3Policy
from .schedule import SchedulePolicy
from .selector import SelectorPolicy

__all__ = ["load_policy", "policy_name", "policy_fingerprint", "what_walks", "run_job", "walks",
           "PolicyError",
           "expand_specs", "load_gains", "BaselinePolicy", "ConstantPolicy", "SchedulePolicy",
           "SelectorPolicy",
           "SB3Policy"]


def expand_specs(specs: list[str]) -> list[str]:
    """``sweep:DIR`` replaced by the run folders of its ``sweep.json`` (in its order)."""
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
    for prefix, cls in (("constant:", ConstantPolicy), ("schedule:", SchedulePolicy),
                        ("selector:", SelectorPolicy)):
        if spec.startswith(prefix):
            path = spec.split(":", 1)[1]
            try:  # a selector loads the specs it names with this same function
                return (cls.load(path, load_policy) if cls is SelectorPolicy
                        else cls.load(path))
            except (FileNotFoundError, ValueError) as e:
                raise PolicyError(str(e)) from None
    return SB3Policy(spec)


def policy_name(spec: str) -> str:
    return load_policy(spec).name


def what_walks(spec: str) -> str | None:
    """For a run folder, one line saying which of its files walks (None for other specs)."""
    if not pathlib.Path(spec).is_dir():
        return None
    policy = load_policy(spec)
    model = pathlib.Path(policy.files[0])
    why = ("the best on the run's selection suites" if model.name == "best_model.zip" else
           "its last save: the run has no best_model.zip, no selection has run yet")
    return f"--policy {spec} walks {model} ({why})"


def policy_fingerprint(spec: str) -> str:
    """A sha256 over the contents of the files that define the policy (weights, statistics,
    base gains; a gains file), so that the same policy under another name or path has the same
    fingerprint and a changed one another; ``baseline`` for the hand-tuned gains."""
    policy = load_policy(spec)
    if not policy.files:
        return policy.name
    digest = hashlib.sha256()
    for path in policy.files:
        digest.update(hashlib.sha256(pathlib.Path(path).read_bytes()).digest())
    return digest.hexdigest()


def walks(args: tuple[str, EpisodeSpec, bool, bool]) -> bool:
    """Whether ``run_job(args)``'s episode succeeds (what a search's pool maps)."""
    return bool(run_job(args)["success"])


def run_job(args: tuple[str, EpisodeSpec, bool, bool]) -> dict:
    """One scored episode: ``(policy spec, episode, record a series?, render a video?)``."""
    spec_str, episode, record, video = args
    policy = load_policy(spec_str)
    return run_policy_episode(policy, episode, record=record, video=video,
                              env_kwargs=getattr(policy, "env_kwargs", None))
