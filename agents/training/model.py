"""The learner a config names: PPO (or sb3-contrib's RecurrentPPO for an LSTM policy), SAC or
TQC, built on CPU and started at the baseline it is a residual on.

A config's ``policy`` is an SB3 policy name (``MlpPolicy``, ``MlpLstmPolicy``) or a policy
class by import path (``module.Class``).
"""

from __future__ import annotations

import importlib
import inspect

from agents.policies.algos import algo_class

__all__ = ["check_hyperparams", "make_model", "rollout_steps", "is_on_policy"]


def is_on_policy(algo: str) -> bool:
    return algo == "ppo"


def policy_object(policy: str):
    """An SB3 policy name as it is, or the class an import path names."""
    if isinstance(policy, str) and "." in policy:
        module, _, name = policy.rpartition(".")
        try:
            return getattr(importlib.import_module(module), name)
        except (ImportError, AttributeError):
            raise ValueError(f"policy {policy!r} does not import") from None
    return policy


def check_hyperparams(where: str, algo: str, policy: str, hyper: dict) -> None:
    """Unknown arguments of the algorithm are a one-line error now, not a TypeError later."""
    policy_object(policy)
    known = set(inspect.signature(algo_class(algo, policy).__init__).parameters) - {
        "self", "policy", "env"}
    unknown = sorted(set(hyper) - known)
    if unknown:
        raise ValueError(f"{where}: unknown {algo.upper()} hyperparameter(s) "
                         f"{', '.join(unknown)}")


def rollout_steps(cfg: dict, n_envs: int) -> int:
    """Env steps per update cycle: PPO trains in whole rollouts (n_steps x n_envs); an
    off-policy learner steps n_envs envs at a time."""
    if not is_on_policy(cfg["algo"]):
        return n_envs
    default = inspect.signature(algo_class("ppo").__init__).parameters["n_steps"].default
    return int(cfg["hyperparams"].get("n_steps", default)) * n_envs


def make_model(cfg: dict, venv, seed: int, tensorboard_log: str | None = None):
    cls = algo_class(cfg["algo"], cfg["policy"])
    return cls(policy_object(cfg["policy"]), venv, seed=seed, tensorboard_log=tensorboard_log,
               verbose=0, device="cpu", **cfg["hyperparams"])
