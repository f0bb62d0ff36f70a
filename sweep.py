"""Seeds and hyperparameter grids of train.py, run as Ray Tune trials.

    python sweep.py --config agents/configs/ppo_residual.yml --seeds 0-4 --out runs/sweep
    python sweep.py --config agents/configs/ppo.yml --seeds 0-1 --grid learning_rate=1e-4,3e-4 \\
        --grid gamma=0.95,0.99 --out runs/sweep_grid
    python sweep.py ... --address ray://head:10001      # the same sweep on a Ray cluster
    python sweep.py ... --resume                       # continue an interrupted sweep

Every trial is the training run ``train.py`` runs (``agents.training.run.train``), with its
own run folder ``<out>/<trial>/`` and its own config file ``<out>/<trial>.yml`` (inheriting the
base config, with the trial's hyperparameters), so a trial is exactly what a person would run
by hand, and
``evaluate.py`` and ``agents.analysis.learning_curve`` read its folder like any other run. Locally,
Ray runs as many trials side by side as there are CPUs (``--cpus-per-trial`` each, one env per
trial by default); with ``--address`` the same command uses a cluster (the project must be
installed on its nodes).

Resuming: an interrupted sweep restarts with ``--resume``. Ray Tune restores its experiment
(``<out>/ray/``), and each trial's ``train.py`` continues its own run folder from the latest
save (``train.py --resume``), with the step count intact; finished trials are not rerun.

The results gather into ``<out>/sweep.json`` and ``sweep.csv``: one row per trial with its
seed, its hyperparameters, the steps it trained and its best ``val`` evaluation (success rate
first, return second; the one its ``best_model.zip`` holds). ``evaluate.py --policy
sweep:<out>`` evaluates every trial's best model; ``python -m agents.analysis.learning_curve
--sweep <out>`` plots every trial's curves on one figure.
"""

from __future__ import annotations

import argparse
import sys

from agents.training.sweep import SweepArgs, sweep


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default="agents/configs/ppo.yml",
                    help="the base config every trial inherits (default: %(default)s)")
    ap.add_argument("--seeds", default="0-4", help="seeds, e.g. 0-4 or 0,2 (default: %(default)s)")
    ap.add_argument("--grid", action="append", default=[], metavar="NAME=V1,V2",
                    help="a hyperparameter's values (repeatable; the grid is their product)")
    ap.add_argument("--out", required=True, help="the sweep's folder")
    ap.add_argument("--timesteps", type=int, default=None, help="per trial (train.py's)")
    ap.add_argument("--eval-freq", type=int, default=None, help="train.py's --eval-freq")
    ap.add_argument("--eval-episodes", type=int, default=None,
                    help="train.py's --eval-episodes")
    ap.add_argument("--eval-set", action="append", default=[], metavar="SET",
                    help="train.py's --eval-set (repeatable: --eval-set val --eval-set "
                         "val_changing selects on both)")
    ap.add_argument("--checkpoint-freq", type=int, default=None,
                    help="train.py's --checkpoint-freq (what an interrupted trial resumes from)")
    ap.add_argument("--n-envs", type=int, default=1, help="envs per trial (default: 1)")
    ap.add_argument("--action-offset", default=None, metavar="GAINS_JSON",
                    help="train.py's --action-offset: every trial a residual around it")
    ap.add_argument("--cpus-per-trial", type=float, default=1.0,
                    help="CPUs Ray reserves for each trial: as many trials run side by side as "
                         "the machine (or cluster) has CPUs over this; raise it with n_envs > 1 "
                         "(default: %(default)s)")
    ap.add_argument("--address", default=None,
                    help="a Ray cluster's address (default: start Ray on this machine)")
    ap.add_argument("--resume", action="store_true", help="continue the sweep in --out")
    return ap.parse_args(argv)


def main(argv=None) -> int:
    a = parse_args(argv)
    return sweep(SweepArgs(
        out=a.out, config=a.config, seeds=a.seeds, grid=a.grid, timesteps=a.timesteps,
        eval_freq=a.eval_freq, eval_episodes=a.eval_episodes, eval_sets=a.eval_set,
        checkpoint_freq=a.checkpoint_freq, n_envs=a.n_envs, action_offset=a.action_offset,
        cpus_per_trial=a.cpus_per_trial, address=a.address, resume=a.resume))


if __name__ == "__main__":
    sys.exit(main())
