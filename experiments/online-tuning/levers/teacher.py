"""A teacher: a policy whose actor itself sees the true conditions (a privileged diagnostic).

the online-tuning study's last untried lever was an observation of the load (and of the ground) that the
robot could sense. Before building one, this asks the question that bounds it: does a policy
that is *told* the truth at every decision (``agents.privileged.PRIVILEGED``: the inclination
under the support foot and 0.2 m ahead, the payload now, the friction underfoot) walk more of
the changing courses than the same fine-tune without it? No estimate from the sensors can tell
the actor more than the truth, so if the teacher gains nothing, neither would the observation.

- A config with ``privileged_actor: true`` trains one (``train.py``): every env is wrapped in
  ``PrivilegedObservation`` and a plain ``MlpPolicy`` reads all of it.
- ``train.py --init-from`` a run trained without the truth starts the teacher from it exactly:
  ``widen_parameters`` gives the first layers of the actor and the critic (and Adam's moments
  for them) zero weights on the new inputs, and ``widen_vecnormalize`` appends statistics of
  mean 0 and variance 1 for them (``PRIVILEGED`` is scaled to about unit size), so before the
  first update the teacher acts as its parent (its weights bit for bit, its actions to 1e-6;
  tested).
- Only a diagnostic walks it: ``teacher:RUN`` in ``benchmarks/changing_screen.py`` (through
  ``agents.policies``, which wraps the episode's env to give it the truth). ``evaluate.py``
  refuses ``teacher:`` specs and ``SB3Policy`` refuses a teacher's run folder: it reads ground
  truth, so it is never a contender.
- A teacher bounds anything only if it reads the truth. ``python -m agents.teacher RUN`` walks
  fresh changing courses and, at every decision where the truth differs from its value at the
  episode's start, compares the teacher's action with its action on the truth frozen at that
  start value (``truth_sensitivity``): the mean absolute difference, in action units.

    python -m agents.teacher runs/residual_change_teacher/s0 --generation 917

Measured (2026-12-19; ``README``, "Toward goal 4"): two 9k fine-tunes with the truth
(``agents/ppo_residual_change_teacher.yml``, from ``models/ppo_residual_30k/s0-s1``) moved
their actions by 0.003 and 0.002 action units on the truth's news, and the truth's first-layer
weights grew to 0.04-0.15 against 1.4 for the other inputs: they had not learned to read it,
so their screen on 96 fresh changing courses (+3 of 96 per seed over their siblings) bounds
nothing. Trained from scratch as the shipped parents were (``agents/ppo_residual_teacher.yml``,
30k decisions, seeds 0-1), seed 0 reads the truth (0.058 action units on its news; seed 1's best
model is its 3k checkpoint, 0.022) and walks 73 of 96 fresh changing courses (generation 918)
against its sibling ``models/ppo_residual_30k/s0``'s 77: −0.042 [−0.115, +0.031]. Knowing the
conditions did not buy the changing courses; no sensed observation of them can do better.
"""

from __future__ import annotations

import pickle

import numpy as np

__all__ = ["widen_parameters", "widen_vecnormalize", "truth_sensitivity", "main"]

# the layers that read the observation (SB3's MlpExtractor, unshared, FlattenExtractor)
FIRST_LAYERS = ("mlp_extractor.policy_net.0.weight", "mlp_extractor.value_net.0.weight")


def widen_parameters(path: str, n_new: int) -> dict:
    """An SB3 model's parameters (``load_from_zip_file``'s dict) with its first layers taking
    ``n_new`` inputs instead of the model's own: the weights of the new inputs, and Adam's
    moments for them, are zero, so the widened policy's output ignores them until it learns."""
    import torch as th
    from stable_baselines3.common.save_util import load_from_zip_file

    _, params, _ = load_from_zip_file(path, device="cpu")
    policy = params["policy"]
    n_old = policy[FIRST_LAYERS[0]].shape[1]
    if n_new < n_old:
        raise ValueError(f"{path}: its model takes {n_old} inputs, more than {n_new}")
    old_shape = tuple(policy[FIRST_LAYERS[0]].shape)
    others = [k for k, v in policy.items() if tuple(v.shape) == old_shape and k not in FIRST_LAYERS]
    if others:  # the optimizer's moments are matched by shape: it must be unambiguous
        raise ValueError(f"{path}: cannot tell its first layers from {', '.join(others)}")

    def widen(t):
        if tuple(t.shape) != old_shape:
            return t
        return th.cat([t, th.zeros(t.shape[0], n_new - n_old, dtype=t.dtype)], dim=1)

    for k in FIRST_LAYERS:
        policy[k] = widen(policy[k])
    for state in params.get("policy.optimizer", {}).get("state", {}).values():
        for k in ("exp_avg", "exp_avg_sq"):
            if k in state:
                state[k] = widen(state[k])
    return params


def widen_vecnormalize(path: str, venv):
    """``VecNormalize.load(path, venv)`` for a ``venv`` whose observation has more entries than
    the statistics: the new entries get mean 0 and variance 1 (and then run as the rest do)."""
    with open(path, "rb") as f:
        vn = pickle.load(f)
    rms = vn.obs_rms
    n_old, n_new = rms.mean.shape[0], venv.observation_space.shape[0]
    if n_new < n_old:
        raise ValueError(f"{path}: statistics of {n_old} observations, more than {n_new}")
    rms.mean = np.concatenate([rms.mean, np.zeros(n_new - n_old)])
    rms.var = np.concatenate([rms.var, np.ones(n_new - n_old)])
    vn.observation_space = venv.observation_space
    vn.set_venv(venv)
    return vn


def truth_sensitivity(policy, specs) -> dict:
    """Walk ``specs`` with a teacher (``SB3Policy(..., teacher=True)``); at each decision where
    the truth differs from the episode's first, the teacher's action against its action with
    the truth frozen at that first value. ``mean_abs``: mean |difference| over those decisions
    and the six gains, in action units (0 for a teacher that ignores the truth)."""
    import gymnasium as gym

    import biped_slope_env  # noqa: F401  (registers BipedSlope-v0)
    from agents.privileged import PRIVILEGED

    k = len(PRIVILEGED)
    diffs, decisions = [], 0
    for spec in specs:
        env = policy.env_wrapper(gym.make("BipedSlope-v0",
                                          **{**policy.env_kwargs, **spec.conditions}))
        obs, _ = env.reset(seed=spec.seed, options={"terrain": spec.terrain})
        first = obs[-k:].copy()
        while True:
            decisions += 1
            action, _ = policy.predict(policy.normalize_obs(obs), deterministic=True)
            if not np.allclose(obs[-k:], first):
                frozen = obs.copy()
                frozen[-k:] = first
                blind, _ = policy.predict(policy.normalize_obs(frozen), deterministic=True)
                diffs.append(np.abs(action - blind))
            obs, _, term, trunc, _ = env.step(action)
            if term or trunc:
                break
        env.close()
    d = np.array(diffs).reshape(-1, 6)
    return {"decisions": decisions, "with_news": len(d),
            "mean_abs": float(d.mean()) if len(d) else 0.0,
            "per_gain": d.mean(axis=0).tolist() if len(d) else [0.0] * 6}


def main(argv=None) -> int:
    import argparse
    import json

    from agents.privileged import PRIVILEGED
    from agents.sb3 import PolicyError, SB3Policy
    from biped_slope_env.benchmark.stratified import stratified_suite

    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", help="a teacher's train.py run folder (privileged_actor)")
    ap.add_argument("--generation", type=int, required=True, help="a train-role draw")
    ap.add_argument("--change", type=int, default=6, help="change courses walked")
    ap.add_argument("--patch", type=int, default=6, help="friction-patch courses walked")
    args = ap.parse_args(argv)
    try:
        policy = SB3Policy(args.run, teacher=True)
    except PolicyError as e:
        ap.error(str(e))
    specs = stratified_suite("train", 0, args.change, generation=args.generation,
                             patch=args.patch)
    out = truth_sensitivity(policy, specs)
    # the actor's first-layer weights per input: the truth's columns against the others'
    norms = np.linalg.norm(policy.model.policy.state_dict()[FIRST_LAYERS[0]].numpy(), axis=0)
    k = len(PRIVILEGED)
    out["actor_column_norm"] = {"other_inputs_mean": float(norms[:-k].mean()),
                                "truth": norms[-k:].tolist()}
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
