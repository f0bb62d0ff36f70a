"""Train PPO to retune the walking controller's gains online (residuals on k1..k5, ω_ref).

    python train.py --timesteps 200000 --n-envs 2 --seed 0 --out runs/ppo_s0

Everything a run writes goes to ``--out``:

    model.zip, vecnormalize.pkl         the latest model and its observation/reward statistics
    best_model.zip, best_vecnormalize.pkl   the best on --eval-set: success rate first, then return
    checkpoints/                        periodic checkpoints (model + VecNormalize)
    tb/                                 TensorBoard logs (tensorboard --logdir runs/)
    evaluations.npz                     every evaluation's returns, lengths and successes
    config.yml                          the full config: arguments, hyperparameters, versions
    summary.json                        timesteps, wall time and fps at the end

Model selection walks the fixed stratified ``val`` suite (biped_slope_env/benchmark/stratified.py):
the same episodes at every evaluation and for every --seed, replayed by
``benchmark.suite_env.SuiteEnv``; ``--eval-set val --eval-set val_changing`` walks a subset of
each as one suite (success rate over the union, then return), for runs meant to win on the
changing courses, of which val's 43-episode subset holds only 7. (Issue 15 tried it on five
fine-tunes: the checkpoints it chose walked no more of the changing courses outside the subset
than val's choices did, 40.2 against 41.4 of 53; the README's "Toward goal 4".) ``heldout`` is
never walked here: naming it is an error.

Ctrl-C or SIGTERM saves the model and statistics before exiting; ``--resume`` continues the run
in ``--out`` from its latest save (model or checkpoint, whichever is further), with the step
count intact, up to ``--timesteps`` in total. ``--init-from RUN`` starts a new run from another
run's best model and its observation statistics (a warm start, e.g. fine-tuning a trained seed on
another draw of the courses): the step count starts at zero, ``--timesteps`` is the new run's own,
and the residual's offset must be the earlier run's.

Progress: a bar on a terminal; otherwise (a log file, CI, nohup) a line every ``--log-every-s``
seconds and after each evaluation, with steps, steps/s (counted from the end of the first
rollout) and the latest evaluation. PPO trains in whole rollouts of n_steps x n_envs: a
``--timesteps`` between two is rounded up, and the run says so. The first run compiles the
controller (numba, about 10 s, once). A bad config, hyperparameter, eval set or action offset is
a one-line error with exit code 2, before anything is written.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import shutil
import signal
import sys
import threading
import time

import numpy as np
import yaml

from agents.ppo import (
    DEFAULT_CONFIG,
    algo_class,
    atomic_checkpoint_callback,
    atomic_save_model,
    atomic_save_vecnormalize,
    latest_save,
    load_config,
    make_model,
    make_vec_env,
    progress_log_callback,
    restore_evaluations,
    rollout_steps,
    success_first_eval_callback,
    time_shares_callback,
)
from biped_slope_env.benchmark.suite_env import suite_course_steps
from biped_slope_env.benchmark.suites import STRATIFIED, suite
from biped_slope_env.fileio import atomic_write_text


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="run folder, e.g. runs/ppo_s0")
    ap.add_argument("--timesteps", type=int, default=None,
                    help="total env steps (decisions) to train for (default: the config's "
                         "n_timesteps); with --resume, the total including what is done. PPO "
                         "trains in whole rollouts (n_steps x n_envs), so this rounds up")
    ap.add_argument("--n-envs", type=int, default=None,
                    help="parallel env processes (default: the config's n_envs)")
    ap.add_argument("--seed", type=int, default=0, help="seed of PPO and of the envs (env i "
                    "gets seed + i)")
    ap.add_argument("--config", default=str(DEFAULT_CONFIG),
                    help="hyperparameters in rl-zoo YAML format (default: %(default)s)")
    ap.add_argument("--resume", action="store_true",
                    help="continue the run in --out from its latest save")
    ap.add_argument("--init-from", default=None, metavar="RUN",
                    help="start from this run folder's best model and observation statistics "
                         "(a warm start; the steps count from zero); not with --resume")
    ap.add_argument("--eval-set", action="append", default=None, metavar="SET",
                    help="what model selection walks (default: val, the fixed stratified val "
                         "suite: the same episodes at every evaluation, for every seed; the "
                         "best model is the one with the highest success rate, then return); "
                         "repeat it to walk several fixed suites as one (--eval-set val "
                         "--eval-set val_changing: --eval-episodes from each); another named "
                         "slope set draws fresh episodes from the eval env's generator")
    ap.add_argument("--eval-freq", type=int, default=10_000,
                    help="evaluate every this many total env steps (default: %(default)s)")
    ap.add_argument("--eval-episodes", type=int, default=None,
                    help="episodes per evaluation, from each --eval-set (default: all of a "
                         "fixed suite, or 8 for other sets; fewer on a fixed suite walks a "
                         "fixed subset spread over its cells)")
    ap.add_argument("--checkpoint-freq", type=int, default=20_000,
                    help="checkpoint every this many total env steps (default: %(default)s)")
    ap.add_argument("--action-offset", default=None, metavar="CONSTANT_JSON",
                    help="train a residual around a fixed action (a file written by "
                         "agents/constant.py); saved as action_offset.json beside the model, "
                         "which evaluate.py applies")
    ap.add_argument("--no-progress", action="store_true",
                    help="no progress bar (on a terminal) and no progress lines (otherwise)")
    ap.add_argument("--log-every-s", type=float, default=60.0,
                    help="when stdout is not a terminal, print steps, steps/s and the latest "
                         "evaluation this often [s] (default: %(default)s)")
    args = ap.parse_args(argv)
    for name in ("timesteps", "n_envs", "eval_freq", "eval_episodes", "checkpoint_freq"):
        v = getattr(args, name)
        if v is not None and v < 1:
            ap.error(f"--{name.replace('_', '-')} must be a positive integer, got {v}")
    args.eval_set = args.eval_set or ["val"]
    return args


def _prepare(args) -> dict:
    """Everything the command line names, checked before anything is written.

    A bad config, eval set, env argument, action offset or run folder raises ``ValueError``
    (or ``FileNotFoundError``) with one line that says what is wrong.
    """
    import gymnasium as gym

    import biped_slope_env  # noqa: F401  (registers BipedSlope-v0)

    cfg = load_config(args.config)
    out = pathlib.Path(args.out)
    holds_run = out.exists() and any(out.iterdir())
    if holds_run and not args.resume:
        raise ValueError(f"{out} already holds a run: pass --resume to continue it, or another "
                         "--out")
    save = latest_save(out) if args.resume and out.exists() else None
    if args.resume and save is None:
        raise ValueError(f"--resume: nothing to resume in {out}")
    offset = None
    if args.action_offset:
        from agents.constant import ConstantPolicy

        offset = ConstantPolicy.load(args.action_offset).action.tolist()
    init = _init_from(args.init_from, offset, cfg) if args.init_from else None
    if init and args.resume:
        raise ValueError("--init-from starts a new run and --resume continues one: pass one")
    anchor = _anchor(args, cfg, out)
    eval_suite = None
    selection = [name for name in STRATIFIED if name != "heldout"]  # val, val_changing
    if "heldout" in args.eval_set:
        raise ValueError("--eval-set heldout: the held-out suite is never walked in training; "
                         f"select on {' or '.join(selection)}")
    if len(set(args.eval_set)) < len(args.eval_set):
        raise ValueError(f"--eval-set names a suite twice: {', '.join(args.eval_set)}")
    if all(name in STRATIFIED for name in args.eval_set):
        eval_suite = [spec for name in args.eval_set
                      for spec in eval_subset(suite(name, 1), args.eval_episodes)]
        eval_kwargs = {**cfg["env_kwargs"], "course_steps": suite_course_steps(eval_suite)}
    elif len(args.eval_set) > 1:
        raise ValueError(f"--eval-set {' --eval-set '.join(args.eval_set)}: only the fixed "
                         f"selection suites ({', '.join(selection)}) walk together")
    else:
        eval_kwargs = {**cfg["env_kwargs"], "slope_set": args.eval_set[0]}
    for kwargs in (cfg["env_kwargs"], eval_kwargs):  # the env's own checks, with its words
        env = gym.make("BipedSlope-v0", **kwargs)
        n_obs = env.observation_space.shape[0]
        env.close()
    widen = bool(init and cfg["normalize"] is not None
                 and _check_statistics(args.init_from, init[1], n_obs, cfg))
    n_envs = args.n_envs or cfg["n_envs"]
    return {"cfg": cfg, "out": out, "save": save, "init": init, "widen": widen, "anchor": anchor,
            "offset": offset, "n_envs": n_envs,
            "total": args.timesteps or cfg["n_timesteps"], "eval_kwargs": eval_kwargs,
            "eval_suite": eval_suite,
            "eval_episodes": len(eval_suite) if eval_suite else args.eval_episodes or 8}


def _init_from(run: str, offset: list | None, cfg: dict) -> tuple[pathlib.Path, pathlib.Path]:
    """(model, vecnormalize) of the run a warm start begins from, checked against this one."""
    folder = pathlib.Path(run)
    model, vn = folder / "best_model.zip", folder / "best_vecnormalize.pkl"
    if not model.exists():
        raise ValueError(f"--init-from {run}: no best_model.zip there")
    if cfg["normalize"] is not None and not vn.exists():
        raise ValueError(f"--init-from {run}: no best_vecnormalize.pkl beside its best model")
    theirs = folder / "action_offset.json"
    theirs = json.loads(theirs.read_text())["action"] if theirs.exists() else None
    if (theirs is None) != (offset is None) or (
            theirs is not None and not np.allclose(theirs, offset)):
        raise ValueError(f"--init-from {run}: its action offset ({theirs}) is not this run's "
                         f"--action-offset ({offset})")
    return model, vn


def _check_statistics(run: str, path: pathlib.Path, n_obs: int, cfg: dict) -> bool:
    """A warm start's observation statistics must be for this config's observation; or, for a
    teacher (``privileged_actor``), for the observation without the truth, which the warm start
    then widens (``agents.teacher``). True when it does."""
    import pickle

    from agents.privileged import PRIVILEGED

    plain = n_obs
    if cfg["privileged_critic"] or cfg["privileged_actor"]:
        n_obs += len(PRIVILEGED)
    try:
        with open(path, "rb") as f:
            shape = pickle.load(f).obs_rms.mean.shape
    except Exception as e:  # noqa: BLE001  (any unpickling failure means a bad file)
        raise ValueError(f"--init-from {run}: {path.name} cannot be read: {e}") from None
    if cfg["privileged_actor"] and shape == (plain,):
        return True
    if shape != (n_obs,):
        raise ValueError(f"--init-from {run}: its observation statistics are for observations "
                         f"of shape {shape}, this config's env gives ({n_obs},)")
    return False


def _anchor(args, cfg: dict, out: pathlib.Path) -> tuple[str, float] | None:
    """(parent run, cost) for a config's ``anchor_cost`` (agents/anchor.py): the run
    ``--init-from`` names, or on ``--resume`` the one the run began from."""
    if not cfg["anchor_cost"]:
        return None
    parent = args.init_from
    if args.resume and (out / "config.yml").exists():
        parent = (yaml.safe_load((out / "config.yml").read_text()) or {}).get(
            "args", {}).get("init_from")
    if parent is None:
        raise ValueError(f"{args.config}: anchor_cost needs --init-from RUN, the run whose "
                         "policy it anchors to")
    from agents.sb3 import SB3Policy

    SB3Policy(parent)  # loads, or a one-line PolicyError (a ValueError)
    return parent, cfg["anchor_cost"]


def eval_subset(specs: list, n: int | None) -> list:
    """``n`` episodes of a suite spread evenly over it (its cells are in order), or all."""
    if n is None or n >= len(specs):
        return list(specs)
    return [specs[i] for i in np.linspace(0, len(specs) - 1, n).round().astype(int)]


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        run = _prepare(args)
    except (ValueError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    out = run["out"]
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    try:
        return _train(args, argv, run)
    except BaseException as e:
        if created and not (out / "model.zip").exists():
            shutil.rmtree(out, ignore_errors=True)  # a run that never started leaves nothing
        if isinstance(e, WarmStartError):
            print(f"error: {e}", file=sys.stderr)
            return 2
        raise


class WarmStartError(ValueError):
    """``--init-from``'s model does not fit the config's policy (found when it is built)."""


def _train(args, argv, run: dict) -> int:
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.teacher import widen_parameters, widen_vecnormalize
    from biped_slope_env.benchmark.report import package_versions
    from biped_slope_env.controller import COMPILE_NOTE, compiled_on_disk

    cfg, out, n_envs, total, offset = (run[k] for k in ("cfg", "out", "n_envs", "total",
                                                         "offset"))
    eval_kwargs = run["eval_kwargs"]
    privileged = cfg["privileged_critic"] or cfg["privileged_actor"]  # agents/privileged.py
    if not compiled_on_disk():
        print(COMPILE_NOTE, flush=True)
    if offset is not None:
        atomic_write_text(out / "action_offset.json", json.dumps(
            {"action": offset, "source": str(args.action_offset)}, indent=2))
    venv = make_vec_env(cfg["env_kwargs"], n_envs, args.seed, normalize=None,
                        action_offset=offset, env_wrapper=cfg["env_wrapper"],
                        privileged=privileged, residual_cost=cfg["residual_cost"],
                        anchor=run["anchor"])
    eval_env = make_vec_env(eval_kwargs, 1, args.seed + 10_000, normalize=None,
                            action_offset=offset, suite=run["eval_suite"],
                            privileged=privileged, residual_cost=cfg["residual_cost"],
                            anchor=run["anchor"])
    if args.resume:
        model_path, vn_path = run["save"]
        if cfg["normalize"] is not None:
            venv = VecNormalize.load(str(vn_path), venv)
            eval_env = VecNormalize.load(str(vn_path), eval_env)
            eval_env.training, eval_env.norm_reward = False, False
        model = algo_class(cfg["policy"]).load(str(model_path), env=venv, device="cpu",
                                               tensorboard_log=str(out / "tb"))
        print(f"resuming {model_path} at {model.num_timesteps} steps")
    else:
        # the earlier run's statistics (a teacher's widened by the truth, agents/teacher.py)
        load_vn = widen_vecnormalize if run["widen"] else VecNormalize.load
        if cfg["normalize"] is not None and run["init"]:
            venv = load_vn(str(run["init"][1]), venv)
            eval_env = load_vn(str(run["init"][1]), eval_env)
            eval_env.training, eval_env.norm_reward = False, False
        elif cfg["normalize"] is not None:
            venv = VecNormalize(venv, **cfg["normalize"])
            eval_env = VecNormalize(eval_env, training=False, norm_obs=True, norm_reward=False,
                                    gamma=cfg["normalize"]["gamma"])
        model = make_model(cfg, venv, args.seed, tensorboard_log=str(out / "tb"))
        if run["init"]:  # this config's hyperparameters, the earlier run's weights
            source = str(run["init"][0])
            try:
                if run["widen"]:  # the truth's inputs start with zero weights
                    source = widen_parameters(source, venv.observation_space.shape[0])
                model.set_parameters(source, device="cpu")
            except (ValueError, RuntimeError) as e:
                raise WarmStartError(f"--init-from {args.init_from}: its model does not fit "
                                     f"this config's policy ({str(e).splitlines()[0]})") from None
            print(f"starting from {run['init'][0]} (a warm start)")

    # PPO trains in whole rollouts: say what will actually run, and make the bar show it
    rollout = rollout_steps(cfg, n_envs)
    remaining = max(0, total - model.num_timesteps)
    to_run = math.ceil(remaining / rollout) * rollout
    if to_run != remaining:
        print(f"PPO trains in whole rollouts of n_steps x n_envs = {rollout:,} steps: running "
              f"{to_run:,} steps (to {model.num_timesteps + to_run:,}), not {remaining:,}")

    def save_vecnormalize(path: pathlib.Path) -> None:
        if isinstance(venv, VecNormalize):
            atomic_save_vecnormalize(venv, path)

    def save_all() -> None:
        atomic_save_model(model, out / "model.zip")
        save_vecnormalize(out / "vecnormalize.pkl")

    def save_best() -> None:  # on a new best: the model and its statistics, atomically
        atomic_save_model(model, out / "best_model.zip")
        save_vecnormalize(out / "best_vecnormalize.pkl")

    per_env = lambda steps: max(1, steps // n_envs)  # noqa: E731  (callbacks count per env)
    eval_cb = success_first_eval_callback(eval_env, run["eval_episodes"],
                                          per_env(args.eval_freq), str(out), save_best)
    if args.resume:
        restore_evaluations(eval_cb, out / "evaluations.npz")
    bar = not args.no_progress and sys.stdout.isatty()
    callbacks = [atomic_checkpoint_callback(per_env(args.checkpoint_freq),
                                            str(out / "checkpoints"), name_prefix="ppo",
                                            save_vecnormalize=True), eval_cb]
    shares_cb = time_shares_callback(eval_cb)
    callbacks.append(shares_cb)
    if not bar and not args.no_progress:  # a log file, CI, nohup: a line every so often
        callbacks.append(progress_log_callback(args.log_every_s, eval_cb,
                                               model.num_timesteps + to_run))
    config = {
        "args": vars(args), "n_envs": n_envs, "total_timesteps": total,
        "timesteps_run_to": model.num_timesteps + to_run,
        "config_file": str(args.config), "config": {k: v for k, v in cfg.items()},
        "eval_env_kwargs": eval_kwargs, "versions": package_versions(),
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

    if threading.current_thread() is threading.main_thread():  # not in a Ray Tune trial
        signal.signal(signal.SIGTERM, on_sigterm)
    t0, steps0 = time.time(), model.num_timesteps
    interrupted = False
    try:
        if to_run > 0:
            model.learn(to_run, callback=CallbackList(callbacks), progress_bar=bar,
                        reset_num_timesteps=not args.resume, tb_log_name="ppo")
    except KeyboardInterrupt:
        interrupted = True
        print(f"\ninterrupted at {model.num_timesteps} steps: saving", file=sys.stderr)
    finally:
        save_all()
        wall = time.time() - t0
        summary = {"timesteps": int(model.num_timesteps), "wall_s": wall,
                   "fps": (model.num_timesteps - steps0) / max(wall, 1e-9),
                   "interrupted": interrupted, "n_envs": n_envs,
                   "time_shares": shares_cb.shares()}
        atomic_write_text(out / "summary.json", json.dumps(summary, indent=2))
        try:
            venv.close()
            eval_env.close()
        except (EOFError, BrokenPipeError, ConnectionError, OSError):
            pass  # workers already gone after a Ctrl-C: nothing left to save there
    sh = summary["time_shares"]
    print(f"saved {out / 'model.zip'} at {model.num_timesteps} steps "
          f"({summary['fps']:.0f} steps/s; beside the environments' {sh['env_s']:.0f} s, "
          f"PPO's updates took {100 * sh['ppo_share_of_env']:.0f}% and evaluations "
          f"{100 * sh['eval_share_of_env']:.0f}%)")
    return 130 if interrupted else 0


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
