"""The SB3 algorithm classes a saved model or a config names (PPO, RecurrentPPO, SAC, TQC):
loading a policy needs them, and so does training, which builds on the policies."""

from __future__ import annotations

__all__ = ["algo_class", "RECURRENT_POLICIES"]

RECURRENT_POLICIES = ("MlpLstmPolicy",)  # policies that need sb3-contrib's RecurrentPPO


def algo_class(algo: str = "ppo", policy: str = "MlpPolicy"):
    """The SB3 algorithm class of ``algo`` (and, for PPO, the policy)."""
    if algo == "sac":
        from stable_baselines3 import SAC

        return SAC
    if algo == "tqc":
        from sb3_contrib import TQC

        return TQC
    if isinstance(policy, str) and policy in RECURRENT_POLICIES:
        from sb3_contrib import RecurrentPPO

        return RecurrentPPO
    from stable_baselines3 import PPO

    return PPO
