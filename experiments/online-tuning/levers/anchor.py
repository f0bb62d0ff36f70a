"""A cost on leaving a parent policy, for fine-tuning a trained run (the online-tuning study, goal 4).

Fine-tuning a trained residual seed on courses whose ground or load changes mid-course
(``train.py --init-from``) bought changing courses and paid for them on static ground: at a
learning rate of 3e-4 the seed-1 fine-tunes lost 8-9 of 126 static ``val`` episodes to their
parent, at 1e-4 they kept them but gained too little (README, "Toward goal 4").
``ParentAnchor`` charges each decision ``cost × mean((a − a_parent)²)``, both the actions the env
receives (offset added, clipped), ``a_parent`` the parent's deterministic action on the same
observation, normalized with the parent's own frozen statistics. Leaving the parent is then
worth it only where it pays in reward (the changing courses, if anywhere), which is the usual
remedy for forgetting when a pretrained policy is fine-tuned (a KL or behaviour-cloning term to
the pretrained policy), here as a reward term so that PPO itself is unchanged.

The parent sees only what the policy sees (this wrapper's observations): no ground truth.

What the data said (README, "Toward goal 4"): screened on seeds 0-1 at cost 1.0
(``agents/ppo_residual_change_anchor.yml``) it gained fewer changing courses than the plain
fine-tune (75, 74 of 96 against 80, 77) and seed 1 still walked 109 of 126 static ``val``
episodes. The premise above did not hold: on a fresh ``train``-role draw of the static cells the
plain fine-tunes are level with their parents (seed 1's parent 115, its fine-tunes 111-117);
the parents had been picked as the best two of five on ``val`` itself. The lever is kept for
what it does, not used by the shipped policy.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np


class ParentAnchor(gym.Wrapper):
    """Lower each decision's reward by ``cost × mean((a_env − a_parent_env)²)``.

    Wraps the env the policy acts on (outermost, after the action offset): ``step`` receives
    the policy's own action, which the inner wrappers turn into the env's. ``offset`` is that
    offset (or None), so that both actions are compared as the env receives them. The charge is
    reported as ``info["anchor_cost"]``.
    """

    def __init__(self, env, parent: str, cost: float, offset=None):
        super().__init__(env)
        from agents.sb3 import SB3Policy

        self.parent = SB3Policy(parent)
        self.cost = float(cost)
        self.offset = None if offset is None else np.asarray(offset, np.float32)
        self._obs = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        return obs, info

    def parent_action(self, obs) -> np.ndarray:
        action, _ = self.parent.predict(self.parent.normalize_obs(obs), deterministic=True)
        return np.asarray(action, np.float64)

    def step(self, action):
        a = np.asarray(action, np.float64)
        if self.offset is not None:
            a = a + self.offset
        a = np.clip(a, -1.0, 1.0)
        charge = self.cost * float(np.mean((a - self.parent_action(self._obs)) ** 2))
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._obs = obs
        return obs, float(reward) - charge, terminated, truncated, {**info, "anchor_cost": charge}
