"""Train PPO to retune the walking controller's gains online (residuals on k1..k5, ω_ref).

    python train.py --timesteps 200000 --n-envs 2 --seed 0 --out runs/ppo_s0

Everything a run writes goes to ``--out``:

    model.zip, vecnormalize.pkl         the latest model and its observation/reward statistics
    best_model.zip, best_vecnormalize.pkl   the best on the held-out slope set (EvalCallback)
    checkpoints/                        periodic checkpoints (model + VecNormalize)
    tb/                                 TensorBoard logs (tensorboard --logdir runs/)
    evaluations.npz                     EvalCallback's results
    config.yml                          the full config: arguments, hyperparameters, versions
    summary.json                        timesteps, wall time and fps at the end

Ctrl-C or SIGTERM saves the model and statistics before exiting; ``--resume`` continues the run
in ``--out`` from its latest save (model or checkpoint, whichever is further), with the step
count intact, up to ``--timesteps`` in total.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import platform
import re
import signal
import sys
import time

import numpy as np
import yaml

from agents.ppo import (
    DEFAULT_CONFIG,
    atomic_checkpoint_callback,
    atomic_save_model,
    atomic_save_vecnormalize,
    load_config,
    make_model,
    make_vec_env,
)
from biped_slope_env.fileio import atomic_write_text


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="run folder, e.g. runs/ppo_s0")
    ap.add_argument("--timesteps", type=int, default=None,
                    help="total env steps (decisions) to train for (default: the config's "
                         "n_timesteps); with --resume, the total including what is done")
    ap.add_argument("--n-envs", type=int, default=None,
                    help="parallel env processes (default: the config's n_envs)")
    ap.add_argument("--seed", type=int, default=0, help="seed of PPO and of the envs (env i "
                    "gets seed + i)")
    ap.add_argument("--config", default=str(DEFAULT_CONFIG),
                    help="hyperparameters in rl-zoo YAML format (default: %(default)s)")
    ap.add_argument("--resume", action="store_true",
                    help="continue the run in --out from its latest save")
    ap.add_argument("--eval-set", default="val",
                    help="held-out slope set for EvalCallback (default: %(default)s)")
    ap.add_argument("--eval-freq", type=int, default=10_000,
                    help="evaluate every this many total env steps (default: %(default)s)")
    ap.add_argument("--eval-episodes", type=int, default=8,
                    help="episodes per evaluation (default: %(default)s)")
    ap.add_argument("--checkpoint-freq", type=int, default=20_000,
                    help="checkpoint every this many total env steps (default: %(default)s)")
    ap.add_argument("--action-offset", default=None, metavar="CONSTANT_JSON",
                    help="train a residual around a fixed action (a file written by "
                         "agents/constant.py); saved as action_offset.json beside the model, "
                         "which evaluate.py applies")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    for name in ("timesteps", "n_envs", "eval_freq", "eval_episodes", "checkpoint_freq"):
        v = getattr(args, name)
        if v is not None and v < 1:
            ap.error(f"--{name.replace('_', '-')} must be a positive integer, got {v}")
    return args


def _latest_save(out: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path] | None:
    """(model, vecnormalize) of the latest save in a run folder, by step count."""
    cands = []
    if (out / "model.zip").exists():
        steps = json.loads((out / "summary.json").read_text())["timesteps"] if (
            out / "summary.json").exists() else -1
        cands.append((steps, out / "model.zip", out / "vecnormalize.pkl"))
    for ck in (out / "checkpoints").glob("ppo_*_steps.zip"):
        m = re.search(r"ppo_(\d+)_steps", ck.name)
        vn = ck.with_name(f"ppo_vecnormalize_{m.group(1)}_steps.pkl")
        cands.append((int(m.group(1)), ck, vn))
    if not cands:
        return None
    _, model, vn = max(cands, key=lambda c: c[0])
    return model, vn


def _restore_evaluations(eval_cb, path: pathlib.Path) -> None:
    """Give a resumed run's EvalCallback the evaluations and best score of the run so far.

    SB3 keeps them in memory only: without this, a resumed run would overwrite
    ``evaluations.npz`` with its own evaluations and take its first one as a new best, replacing
    a better ``best_model.zip``.
    """
    if not path.exists():
        return
    with np.load(path) as d:
        eval_cb.evaluations_timesteps = [int(t) for t in d["timesteps"]]
        eval_cb.evaluations_results = [list(r) for r in d["results"]]
        eval_cb.evaluations_length = [list(n) for n in d["ep_lengths"]]
    if eval_cb.evaluations_results:
        eval_cb.best_mean_reward = float(max(np.mean(r) for r in eval_cb.evaluations_results))


def main(argv=None) -> int:
    args = parse_args(argv)
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback
    from stable_baselines3.common.vec_env import VecNormalize

    import biped_slope_env

    out = pathlib.Path(args.out)
    cfg = load_config(args.config)
    n_envs = args.n_envs or cfg["n_envs"]
    total = args.timesteps or cfg["n_timesteps"]
    if out.exists() and any(out.iterdir()) and not args.resume:
        print(f"{out} already holds a run: pass --resume to continue it, or another --out",
              file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    offset = None
    if args.action_offset:
        from agents.constant import ConstantPolicy

        offset = ConstantPolicy.load(args.action_offset).action.tolist()
        atomic_write_text(out / "action_offset.json", json.dumps(
            {"action": offset, "source": str(args.action_offset)}, indent=2))
    venv = make_vec_env(cfg["env_kwargs"], n_envs, args.seed, normalize=None,
                        action_offset=offset)
    eval_kwargs = {**cfg["env_kwargs"], "slope_set": args.eval_set}
    eval_env = make_vec_env(eval_kwargs, 1, args.seed + 10_000, normalize=None,
                            action_offset=offset)
    if args.resume:
        save = _latest_save(out)
        if save is None:
            print(f"--resume: nothing to resume in {out}", file=sys.stderr)
            return 2
        model_path, vn_path = save
        if cfg["normalize"] is not None:
            venv = VecNormalize.load(str(vn_path), venv)
            eval_env = VecNormalize.load(str(vn_path), eval_env)
            eval_env.training, eval_env.norm_reward = False, False
        model = PPO.load(str(model_path), env=venv, device="cpu",
                         tensorboard_log=str(out / "tb"))
        print(f"resuming {model_path} at {model.num_timesteps} steps")
    else:
        if cfg["normalize"] is not None:
            venv = VecNormalize(venv, **cfg["normalize"])
            eval_env = VecNormalize(eval_env, training=False, norm_obs=True, norm_reward=False,
                                    gamma=cfg["normalize"]["gamma"])
        model = make_model(cfg, venv, args.seed, tensorboard_log=str(out / "tb"))

    def save_vecnormalize(path: pathlib.Path) -> None:
        if isinstance(venv, VecNormalize):
            atomic_save_vecnormalize(venv, path)

    def save_all() -> None:
        atomic_save_model(model, out / "model.zip")
        save_vecnormalize(out / "vecnormalize.pkl")

    class SaveBest(BaseCallback):  # on a new best: the model and its statistics, atomically
        def _on_step(self) -> bool:
            atomic_save_model(self.model, out / "best_model.zip")
            save_vecnormalize(out / "best_vecnormalize.pkl")
            return True

    per_env = lambda steps: max(1, steps // n_envs)  # noqa: E731  (callbacks count per env)
    eval_cb = EvalCallback(eval_env, n_eval_episodes=args.eval_episodes,
                           eval_freq=per_env(args.eval_freq), best_model_save_path=None,
                           log_path=str(out), deterministic=True, callback_on_new_best=SaveBest())
    if args.resume:
        _restore_evaluations(eval_cb, out / "evaluations.npz")
    callbacks = CallbackList([
        atomic_checkpoint_callback(per_env(args.checkpoint_freq), str(out / "checkpoints"),
                                   name_prefix="ppo", save_vecnormalize=True),
        eval_cb,
    ])
    config = {
        "args": vars(args), "n_envs": n_envs, "total_timesteps": total,
        "config_file": str(args.config), "config": {k: v for k, v in cfg.items()},
        "eval_env_kwargs": eval_kwargs,
        "versions": {"python": platform.python_version(),
                     "biped_slope_env": getattr(biped_slope_env, "__version__", "0.1.0"),
                     **_versions()},
        "command": " ".join(["python train.py", *(argv if argv is not None else sys.argv[1:])]),
    }
    if args.resume and (out / "config.yml").exists():  # keep the commands that came before
        try:
            old = yaml.safe_load((out / "config.yml").read_text()) or {}
        except yaml.YAMLError:
            old = {}
        config["earlier_commands"] = [*old.get("earlier_commands", []),
                                      *([old["command"]] if "command" in old else [])]
    atomic_write_text(out / "config.yml", yaml.safe_dump(_plain(config), sort_keys=False))

    def on_sigterm(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_sigterm)
    remaining = total - model.num_timesteps
    t0, steps0 = time.time(), model.num_timesteps
    interrupted = False
    try:
        if remaining > 0:
            model.learn(remaining, callback=callbacks, progress_bar=not args.no_progress,
                        reset_num_timesteps=not args.resume, tb_log_name="ppo")
    except KeyboardInterrupt:
        interrupted = True
        print(f"\ninterrupted at {model.num_timesteps} steps: saving", file=sys.stderr)
    finally:
        save_all()
        wall = time.time() - t0
        summary = {"timesteps": int(model.num_timesteps), "wall_s": wall,
                   "fps": (model.num_timesteps - steps0) / max(wall, 1e-9),
                   "interrupted": interrupted, "n_envs": n_envs}
        atomic_write_text(out / "summary.json", json.dumps(summary, indent=2))
        try:
            venv.close()
            eval_env.close()
        except (EOFError, BrokenPipeError, ConnectionError, OSError):
            pass  # workers already gone after a Ctrl-C: nothing left to save there
    print(f"saved {out / 'model.zip'} at {model.num_timesteps} steps "
          f"({summary['fps']:.0f} steps/s)")
    return 130 if interrupted else 0


def _versions() -> dict:
    import gymnasium
    import mujoco
    import stable_baselines3
    import torch

    return {"mujoco": mujoco.__version__, "gymnasium": gymnasium.__version__,
            "stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__}


def _plain(obj):
    """YAML-safe copy (tuples to lists)."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if obj is None or type(obj) in (bool, int, float, str):
        return obj
    return str(obj)


if __name__ == "__main__":
    sys.exit(main())
