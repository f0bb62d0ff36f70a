"""Train a learner (PPO by default; SAC or TQC) to retune the walking controller's gains online.

    python train.py --config agents/configs/ppo_residual.yml --seed 2 --out runs/ppo_residual/s2

The config says everything a run needs (agents/training/config.py): the learner and its
hyperparameters, the env and where its episodes come from, the residual's base gains, any
warm start, and model selection. A flag given here overrides the config's value. Everything a
run writes goes to --out:

    model.zip, vecnormalize.pkl         the latest model and its observation statistics
    best_model.zip, best_vecnormalize.pkl   the best on the selection suites: success rate
                                        first, then return
    action_offset.json                  a residual run's base gains (evaluate.py applies them)
    checkpoints/                        periodic checkpoints (model + statistics; and an
                                        off-policy learner's replay buffer)
    tb/                                 TensorBoard logs (tensorboard --logdir runs/)
    evaluations.npz                     every evaluation's returns, lengths and successes
    config.yml                          the resolved config in full, the command, versions
    summary.json                        steps, wall time and where the time went

Model selection walks fixed suites (default val): the same episodes at every evaluation and
for every --seed. dev and heldout are never walked here: naming either is an error.

Ctrl-C or SIGTERM saves the model and its statistics and exits with 130. --resume continues
the run in --out from its latest save (model or checkpoint, whichever is further) up to
--timesteps in total. PPO learns from whole rollouts of n_steps x n_envs: steps of a rollout
cut short were never learned from, so a resumed PPO run continues from the last whole rollout,
and a --timesteps between two rollouts rounds up to the next; the run says so. --init-from RUN
starts a new run from another run's best model and observation statistics (a warm start: the
step count starts at zero and --timesteps is this run's own).

Progress: a bar on a terminal; otherwise (a log file, CI, nohup) a line every --log-every-s
seconds and after each evaluation. The first run on a machine compiles the controller (numba;
the run says so and how long it takes). A bad config, flag, eval set or offset is a one-line
error with exit code 2, before anything is written.
"""

from __future__ import annotations

import argparse
import sys

from agents.training.config import DEFAULT_CONFIG
from agents.training.run import TrainArgs, print_config, train


def parse_args(argv=None) -> argparse.Namespace:
    """The command line, checked (a bad flag: usage and exit 2)."""
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="run folder, e.g. runs/ppo_s0")
    ap.add_argument("--config", default=None,
                    help="the run's config, rl-zoo YAML with 'base:' inheritance (default: "
                         "agents/configs/ppo.yml)")
    ap.add_argument("--seed", type=int, default=0,
                    help="seed of the learner and of the envs (env i gets seed + i)")
    ap.add_argument("--timesteps", type=int, default=None,
                    help="total env steps (decisions) to train for (default: the config's "
                         "n_timesteps); with --resume, the total including what is done")
    ap.add_argument("--n-envs", type=int, default=None,
                    help="parallel env processes (default: the config's n_envs)")
    ap.add_argument("--resume", action="store_true",
                    help="continue the run in --out from its latest save")
    ap.add_argument("--init-from", default=None, metavar="RUN",
                    help="start from this run folder's best model and observation statistics "
                         "(default: the config's init_from); not with --resume")
    ap.add_argument("--action-offset", default=None, metavar="GAINS_JSON",
                    help="train a residual around these gains, constant or schedule (default: "
                         "the config's action_offset)")
    ap.add_argument("--eval-set", action="append", default=None, metavar="SET",
                    help="a fixed suite model selection walks, val or val_changing (repeatable: "
                         "walked as one; default: the config's eval_sets, val)")
    ap.add_argument("--eval-freq", type=int, default=None,
                    help="evaluate every this many total env steps (default: the config's)")
    ap.add_argument("--eval-episodes", type=int, default=None,
                    help="episodes per evaluation from each suite: a fixed subset spread over "
                         "its cells (default: the config's, or all)")
    ap.add_argument("--checkpoint-freq", type=int, default=None,
                    help="checkpoint every this many total env steps (default: the config's)")
    ap.add_argument("--no-progress", action="store_true",
                    help="no progress bar (on a terminal) and no progress lines (otherwise)")
    ap.add_argument("--log-every-s", type=float, default=60.0,
                    help="when stdout is not a terminal, print progress this often [s] "
                         "(default: %(default)s)")
    ap.add_argument("--torch-threads", type=int, default=1,
                    help="torch's intra-op threads (default: %(default)s: the networks are "
                         "small, and the simulation wants the other cores)")
    ap.add_argument("--print-config", action="store_true",
                    help="print the resolved config (its base chain merged) and exit")
    args = ap.parse_args(argv)
    args.config = args.config or str(DEFAULT_CONFIG)
    for name in ("timesteps", "n_envs", "eval_freq", "eval_episodes", "checkpoint_freq",
                 "torch_threads"):
        v = getattr(args, name)
        if v is not None and v < 1:
            ap.error(f"--{name.replace('_', '-')} must be a positive integer, got {v}")
    return args


def train_args(args: argparse.Namespace, argv=None) -> TrainArgs:
    """The parsed command line as the library's ``TrainArgs``."""
    return TrainArgs(
        out=args.out, config=args.config, seed=args.seed, timesteps=args.timesteps,
        n_envs=args.n_envs, resume=args.resume, init_from=args.init_from,
        action_offset=args.action_offset, eval_sets=args.eval_set, eval_freq=args.eval_freq,
        eval_episodes=args.eval_episodes, checkpoint_freq=args.checkpoint_freq,
        progress=not args.no_progress, log_every_s=args.log_every_s,
        torch_threads=args.torch_threads,
        command=" ".join(["python train.py", *(sys.argv[1:] if argv is None else argv)]))


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.print_config:
        return print_config(args.config)
    return train(train_args(args, argv))


if __name__ == "__main__":
    sys.exit(main())
