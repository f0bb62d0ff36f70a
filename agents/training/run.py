"""One training run: its arguments (``TrainArgs``), everything they name checked before anything
is written (``prepare`` -> ``Prepared``), and the run itself (``train``), which ``train.py``
calls and ``sweep.py``'s trials call too.

``train`` builds the training and selection envs (``envs``), the learner (``model``) or the
save it resumes from (``saving``), its callbacks (``callbacks``), writes ``config.yml``, learns,
and saves on the way out, Ctrl-C and SIGTERM included. ``train.py``'s help describes the run
folder it writes.
"""

from __future__ import annotations

import dataclasses
import json
import math
import pathlib
import shutil
import sys
import time
from dataclasses import dataclass, field

import numpy as np
import yaml

from agents.harness.workers import interrupts_raise
from agents.training.config import DEFAULT_CONFIG, load_config
from agents.training.selection import load_skip, selection_suite
from biped_slope_env.fileio import atomic_write_text

__all__ = ["TrainArgs", "Prepared", "prepare", "train", "print_config", "WarmStartError",
           "SELECTION_SUITES"]

SELECTION_SUITES = ("val", "val_changing", "select")  # the fixed suites selection may walk


@dataclass
class TrainArgs:
    """What a run is asked to do; a field left None takes the config's value."""

    out: str
    """The run folder, e.g. ``runs/ppo_s0``."""
    config: str = str(DEFAULT_CONFIG)
    """The run's config: rl-zoo YAML with ``base:`` inheritance."""
    seed: int = 0
    """Seed of the learner and of the envs (env i gets seed + i)."""
    timesteps: int | None = None
    """Total env steps (decisions); with ``resume``, the total including what is done."""
    n_envs: int | None = None
    """Parallel env processes."""
    resume: bool = False
    """Continue the run in ``out`` from its latest save."""
    init_from: str | None = None
    """Start from this run folder's best model and observation statistics (a warm start)."""
    action_offset: str | None = None
    """Train a residual around these gains (a constant or schedule JSON)."""
    eval_sets: list[str] | None = None
    """The fixed suites model selection walks, as one (``SELECTION_SUITES``)."""
    eval_freq: int | None = None
    """Evaluate every this many total env steps."""
    eval_episodes: int | None = None
    """Episodes per evaluation from each suite: a fixed subset spread over its cells."""
    checkpoint_freq: int | None = None
    """Checkpoint every this many total env steps."""
    progress: bool = True
    """A bar on a terminal, a line every ``log_every_s`` otherwise; False: neither."""
    log_every_s: float = 60.0
    """Without a terminal, a progress line this often [s]."""
    torch_threads: int = 1
    """torch's intra-op threads (the networks are small; the simulation wants the cores)."""
    command: str = ""
    """The command that asked for the run, recorded in ``config.yml``."""


@dataclass
class Prepared:
    """A run's config and settings, resolved from ``TrainArgs`` and checked."""

    cfg: dict
    """The resolved config (``config.load_config``)."""
    out: pathlib.Path
    """The run folder."""
    save: tuple | None
    """(model, statistics) to resume from, or None."""
    init: tuple | None
    """(model, statistics) of a warm start, or None."""
    init_from: str | None
    """The warm start's run folder."""
    base_path: str | None
    """The residual's base gains file."""
    n_envs: int
    """Training envs."""
    total: int
    """Total env steps."""
    eval_kwargs: dict
    """The selection env's arguments."""
    eval_suite: list = field(repr=False)
    """The selection episodes."""
    eval_sets: list[str] = field(default_factory=list)
    """The suites they come from."""
    eval_episodes: int | None = None
    """Episodes per suite."""
    eval_freq: int = 0
    """Env steps between evaluations."""
    checkpoint_freq: int = 0
    """Env steps between checkpoints."""


def print_config(path: str) -> int:
    """Print the resolved config (its base chain merged): 0, or 2 with a one-line error."""
    try:
        cfg = load_config(path)
    except (ValueError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"# {' <- '.join(cfg['chain'])}")
    print(yaml.safe_dump({"BipedSlope-v0": cfg["resolved"]}, sort_keys=False), end="")
    return 0


def prepare(args: TrainArgs) -> Prepared:
    """Everything the config and the command line name, checked before anything is written.

    A bad config, eval set, env argument, offset or run folder raises ``ValueError`` (or
    ``FileNotFoundError``) with one line that says what is wrong.
    """
    import gymnasium as gym

    import biped_slope_env  # noqa: F401  (registers BipedSlope-v0)
    from agents.policies.gains import load_gains
    from biped_slope_env.benchmark.suite_env import suite_course_steps

    cfg = load_config(args.config)
    out = pathlib.Path(args.out)
    if out.exists() and any(out.iterdir()) and not args.resume:
        raise ValueError(f"{out} already holds a run: pass --resume to continue it, or another "
                         "--out")
    save = None
    if args.resume:
        from agents.training.saving import latest_save

        save = latest_save(out) if out.exists() else None
        if save is None:
            raise ValueError(f"--resume: nothing to resume in {out}")
    init_from = args.init_from or (None if args.resume else cfg["init_from"])
    if args.init_from and args.resume:
        raise ValueError("--init-from starts a new run and --resume continues one: pass one")
    base_path = args.action_offset or cfg["action_offset"]
    if base_path is not None:
        load_gains(base_path)  # a one-line error for a missing or bad file
    init = _init_from(init_from, base_path, cfg) if init_from else None
    eval_sets = args.eval_sets or cfg["eval_sets"]
    for name in eval_sets:
        if name not in SELECTION_SUITES:
            raise ValueError(f"eval set {name!r}: model selection walks "
                             f"{' or '.join(SELECTION_SUITES)}"
                             + (f" ({name} is never walked in training)"
                                if name in ("dev", "dev2", "final") else ""))
    if len(set(eval_sets)) < len(eval_sets):
        raise ValueError(f"eval sets name a suite twice: {', '.join(eval_sets)}")
    n_eval = args.eval_episodes or cfg["eval_episodes"]
    skip = load_skip(cfg["eval_skip"], eval_sets, n_eval) if cfg["eval_skip"] else frozenset()
    eval_suite = selection_suite(eval_sets, n_eval, skip)
    if not eval_suite:
        raise ValueError(f"eval_skip {cfg['eval_skip']}: it skips every selection episode")
    eval_kwargs = {**cfg["env_kwargs"], "course_steps": suite_course_steps(eval_suite)}
    for kwargs in (cfg["env_kwargs"], eval_kwargs):  # the env's own checks, with its words
        env = gym.make("BipedSlope-v0", **kwargs)
        n_obs = env.observation_space.shape[0]
        env.close()
    if init and cfg["normalize"] is not None:
        _check_statistics(init_from, init[1], n_obs)
    return Prepared(cfg=cfg, out=out, save=save, init=init, init_from=init_from,
                    base_path=base_path, n_envs=args.n_envs or cfg["n_envs"],
                    total=args.timesteps or cfg["n_timesteps"], eval_kwargs=eval_kwargs,
                    eval_suite=eval_suite, eval_sets=eval_sets, eval_episodes=n_eval,
                    eval_freq=args.eval_freq or cfg["eval_freq"],
                    checkpoint_freq=args.checkpoint_freq or cfg["checkpoint_freq"])


def _init_from(run: str, base_path: str | None, cfg: dict):
    """(model, vecnormalize) of the run a warm start begins from, checked against this one."""
    from agents.policies.gains import load_gains
    from agents.policies.sb3 import OFFSET_FILE

    folder = pathlib.Path(run)
    model, vn = folder / "best_model.zip", folder / "best_vecnormalize.pkl"
    if not model.exists():
        raise ValueError(f"init_from {run}: no best_model.zip there")
    if cfg["normalize"] is not None and not vn.exists():
        raise ValueError(f"init_from {run}: no best_vecnormalize.pkl beside its best model")
    theirs = folder / OFFSET_FILE
    if theirs.exists() != (base_path is not None) or (
            base_path is not None and not _same_gains(load_gains(theirs), load_gains(base_path))):
        raise ValueError(f"init_from {run}: its action offset "
                         f"({'none' if not theirs.exists() else theirs}) is not this run's "
                         f"({base_path or 'none'})")
    return model, vn


def _same_gains(a, b) -> bool:
    if hasattr(a, "action") and hasattr(b, "action"):
        return bool(np.allclose(a.action, b.action))
    return (getattr(a, "inputs", None) == getattr(b, "inputs", None)
            and all(np.array_equal(x, y) for x, y in zip(getattr(a, "grid", []),
                                                        getattr(b, "grid", []), strict=True))
            and np.array_equal(getattr(a, "actions", None), getattr(b, "actions", None)))


def _check_statistics(run: str, path: pathlib.Path, n_obs: int) -> None:
    """A warm start's observation statistics must be for this config's observation."""
    import pickle

    try:
        with open(path, "rb") as f:
            shape = pickle.load(f).obs_rms.mean.shape
    except Exception as e:  # noqa: BLE001  (any unpickling failure means a bad file)
        raise ValueError(f"init_from {run}: {path.name} cannot be read: {e}") from None
    if shape != (n_obs,):
        raise ValueError(f"init_from {run}: its observation statistics are for observations "
                         f"of shape {shape}, this config's env gives ({n_obs},)")


class WarmStartError(ValueError):
    """``init_from``'s model does not fit the config's policy (found when it is built)."""


def train(args: TrainArgs) -> int:
    """One training run from start to end: 0, 2 (a one-line error, nothing written) or 130."""
    try:
        run = prepare(args)
    except (ValueError, FileNotFoundError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    out = run.out
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    with interrupts_raise():
        try:
            return _train(args, run)
        except BaseException as e:
            if created and not (out / "model.zip").exists():
                shutil.rmtree(out, ignore_errors=True)  # a run that never started leaves nothing
            if isinstance(e, WarmStartError):
                print(f"error: {e}", file=sys.stderr)
                return 2
            if isinstance(e, KeyboardInterrupt):
                print("interrupted before the first save: nothing written", file=sys.stderr)
                return 130
            raise


def _train(args: TrainArgs, run: Prepared) -> int:
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.harness.report import package_versions
    from agents.policies.algos import algo_class
    from agents.policies.sb3 import OFFSET_FILE
    from agents.training import callbacks as cbs
    from agents.training.config import build
    from agents.training.envs import make_vec_env
    from agents.training.model import is_on_policy, make_model, rollout_steps
    from agents.training.saving import (
        atomic_save_model,
        atomic_save_replay_buffer,
        atomic_save_vecnormalize,
        replay_buffer_path,
        restore_evaluations,
    )
    from biped_slope_env.controller import compile_notice

    cfg, out, n_envs, total = run.cfg, run.out, run.n_envs, run.total
    import torch

    torch.set_num_threads(args.torch_threads)
    compile_notice()
    if run.base_path is not None:
        # the whole base file: a schedule needs its load estimator as well as its table
        data = json.loads(pathlib.Path(run.base_path).read_text())
        atomic_write_text(out / OFFSET_FILE, json.dumps(
            {**data, "source": str(run.base_path)}, indent=2))
    venv = make_vec_env(cfg["env_kwargs"], n_envs, args.seed, env_wrapper=cfg["env_wrapper"],
                        base_path=run.base_path, learning_wrapper=cfg["learning_wrapper"])
    eval_env = make_vec_env(run.eval_kwargs, 1, args.seed + 10_000, suite=run.eval_suite,
                            base_path=run.base_path,
                            learning_wrapper=cfg["learning_wrapper"])
    on_policy = is_on_policy(cfg["algo"])
    rollout = rollout_steps(cfg, n_envs)
    if args.resume:
        model_path, vn_path = run.save
        if cfg["normalize"] is not None:
            venv = VecNormalize.load(str(vn_path), venv)
            eval_env = VecNormalize.load(str(vn_path), eval_env)
            eval_env.training, eval_env.norm_reward = False, False
        model = algo_class(cfg["algo"], cfg["policy"]).load(
            str(model_path), env=venv, device="cpu", tensorboard_log=str(out / "tb"))
        if on_policy and model.num_timesteps % rollout:
            learned = model.num_timesteps - model.num_timesteps % rollout
            print(f"resuming {model_path}: {model.num_timesteps:,} steps collected, "
                  f"{learned:,} learned from (whole rollouts of {rollout:,}); continuing from "
                  f"{learned:,}")
            model.num_timesteps = learned
        else:
            print(f"resuming {model_path} at {model.num_timesteps:,} steps")
        buffer = replay_buffer_path(model_path)
        if not on_policy and buffer.exists():
            model.load_replay_buffer(str(buffer))
    else:
        if cfg["normalize"] is not None and run.init:
            venv = VecNormalize.load(str(run.init[1]), venv)
            eval_env = VecNormalize.load(str(run.init[1]), eval_env)
            eval_env.training, eval_env.norm_reward = False, False
        elif cfg["normalize"] is not None:
            venv = VecNormalize(venv, **cfg["normalize"])
            eval_env = VecNormalize(eval_env, training=False, norm_obs=True, norm_reward=False,
                                    gamma=cfg["normalize"]["gamma"])
        model = make_model(cfg, venv, args.seed, tensorboard_log=str(out / "tb"))
        if run.init:  # this config's hyperparameters, the earlier run's weights
            try:
                model.set_parameters(str(run.init[0]), device="cpu")
            except (ValueError, RuntimeError) as e:
                raise WarmStartError(f"init_from {run.init_from}: its model does not fit "
                                     f"this config's policy ({str(e).splitlines()[0]})") from None
            print(f"starting from {run.init[0]} (a warm start)")

    remaining = max(0, total - model.num_timesteps)
    to_run = math.ceil(remaining / rollout) * rollout
    if to_run != remaining:
        print(f"PPO learns from whole rollouts of n_steps x n_envs = {rollout:,} steps: running "
              f"{to_run:,} steps (to {model.num_timesteps + to_run:,}), not {remaining:,}")

    def save_vecnormalize(path: pathlib.Path) -> None:
        if isinstance(venv, VecNormalize):
            atomic_save_vecnormalize(venv, path)

    def save_all() -> None:
        atomic_save_model(model, out / "model.zip")
        save_vecnormalize(out / "vecnormalize.pkl")
        if not on_policy:
            atomic_save_replay_buffer(model, out / "model.zip")

    def save_best() -> None:  # on a new best: the model and its statistics, atomically
        atomic_save_model(model, out / "best_model.zip")
        save_vecnormalize(out / "best_vecnormalize.pkl")

    per_env = lambda steps: max(1, steps // n_envs)  # noqa: E731  (callbacks count per env)
    eval_cb = cbs.success_first_eval_callback(eval_env, len(run.eval_suite),
                                              per_env(run.eval_freq), str(out), save_best)
    if args.resume:
        restore_evaluations(eval_cb, out / "evaluations.npz")
    bar = args.progress and sys.stdout.isatty()
    shares_cb = cbs.time_shares_callback(eval_cb)
    callbacks = [cbs.atomic_checkpoint_callback(per_env(run.checkpoint_freq),
                                                str(out / "checkpoints"), name_prefix="model",
                                                save_vecnormalize=True,
                                                save_replay_buffer=not on_policy),
                 eval_cb, shares_cb]
    callbacks += [build([pair]) for pair in cfg["callback"]]
    if bar:
        callbacks.append(cbs.progress_bar_callback(model.num_timesteps + to_run))
    elif not not args.progress:  # a log file, CI, nohup: a line every so often
        callbacks.append(cbs.progress_log_callback(args.log_every_s, eval_cb,
                                                   model.num_timesteps + to_run))
    config = {
        "args": {k: v for k, v in dataclasses.asdict(args).items() if k != "command"},
        "n_envs": n_envs, "total_timesteps": total,
        "timesteps_run_to": model.num_timesteps + to_run, "config_file": str(args.config),
        "config_chain": cfg["chain"],
        "config": {**cfg["resolved"], "env_kwargs": cfg["env_kwargs"], "init_from":
                   run.init_from, "action_offset": run.base_path,
                   "eval_sets": run.eval_sets, "eval_episodes": run.eval_episodes,
                   "eval_freq": run.eval_freq, "checkpoint_freq": run.checkpoint_freq,
                   "n_envs": n_envs, "n_timesteps": total},
        "eval_env_kwargs": run.eval_kwargs, "versions": package_versions(),
        "command": args.command,
    }
    if args.resume and (out / "config.yml").exists():  # keep the commands that came before
        try:
            old = yaml.safe_load((out / "config.yml").read_text()) or {}
        except yaml.YAMLError:
            old = {}
        config["earlier_commands"] = [*old.get("earlier_commands", []),
                                      *([old["command"]] if "command" in old else [])]
    atomic_write_text(out / "config.yml", yaml.safe_dump(_plain(config), sort_keys=False))

    t0, steps0 = time.time(), model.num_timesteps
    interrupted = False
    try:
        if to_run > 0:
            model.learn(to_run, callback=CallbackList(callbacks), progress_bar=False,
                        reset_num_timesteps=not args.resume, tb_log_name=cfg["algo"])
    except KeyboardInterrupt:
        interrupted = True
        print(f"\ninterrupted at {model.num_timesteps:,} steps: saving", file=sys.stderr)
    finally:
        save_all()
        wall = time.time() - t0
        summary = {"timesteps": int(model.num_timesteps), "wall_s": wall,
                   "fps": (model.num_timesteps - steps0) / max(wall, 1e-9),
                   "interrupted": interrupted, "n_envs": n_envs, "algo": cfg["algo"],
                   "time_shares": shares_cb.shares()}
        atomic_write_text(out / "summary.json", json.dumps(summary, indent=2))
        try:
            venv.close()
            eval_env.close()
        except (EOFError, BrokenPipeError, ConnectionError, OSError):
            pass  # workers already gone after a Ctrl-C: nothing left to save there
    print(f"saved {out / 'model.zip'} at {model.num_timesteps:,} steps "
          f"({summary['fps']:.1f} steps/s){cbs.shares_text(summary['time_shares'])}")
    if not (out / "best_model.zip").exists():
        print(f"no best model yet: no selection has run in {model.num_timesteps:,} steps "
              f"(one runs every {run.eval_freq:,}); evaluate.py --policy {out} walks "
              f"{out / 'model.zip'}")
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
