"""Benchmark policies against the hand-tuned controller over slope sets, on identical episodes.

    python evaluate.py --policy baseline --policy constant:models/contenders/constant_strat.json \\
        --policy models/ppo --slope-set val --workers 2 --out results/val

Policies (--policy, repeatable; the first is the one under test, compared with every other):
  baseline              the hand-tuned gains (the zero action)
  constant:PATH         a fixed residual action from a JSON file (models/contenders/)
  schedule:PATH         gains interpolated over what the controller knows (its T, slope
                        estimate, DOB) from a JSON table, e.g. models/contenders/rule_T2.json
  selector:PATH         per T band and load estimate, one of several gain sets, e.g.
                        models/contenders/selector.json
  PATH                  a train.py run folder or an SB3 model .zip (its statistics, base gains
                        and observation settings come with it; loading unpickles: trust it)
  sweep:DIR             every trial of a sweep gathered by sweep.py

Ground (--slope-set and --terrain, repeatable; default: paper): the named sets (flat, paper,
uphill, downhill, mixed, steep, test, train, hard), whose episodes each draw their own
nuisances (slope start +-2 cm, angle +-0.5 deg, friction 0.8-1.2; --exact walks the grounds as
given), a custom ground "x_start:angle_deg,...", or a fixed stratified suite (val, val_changing,
select, dev, dev2, final: defined by their own seeds; --episodes, --seed, --exact and --steps do not
apply to them; dev2 and final walk every episode as its nuisance variants, scored together;
final, the held-out test suite, is walked only with --final, once per policy: the held-out
ledger, ledger/heldout_walks.json, records each walk and refuses a policy that has one).
--condition NAME=VALUE fixes a task condition for every episode. docs/benchmark.md describes
the suites and the statistics.

Written to --out (each file atomically): results.json, results.csv and results.md (success
rates with intervals, the other metrics with theirs, paired comparisons against the first
policy, per-cell tables on the stratified suites), episodes.json (every episode), manifest.json
(command, versions, commit, date), plots (not with --no-plots) and episode.mp4 (--video).
Progress: a bar on a terminal; in a log file, a line a minute on stderr. Ctrl-C (or SIGTERM)
stops the workers, keeps the finished episodes in episodes.partial.json and exits 130; the same
command with --resume runs only the episodes left, with results identical, episode for episode,
to a walk never interrupted (a resumed --final walk says so in the ledger).
"""

from __future__ import annotations

import argparse
import sys

from agents.evaluation import DEFAULT_STEPS, LEDGER, EvaluateArgs, evaluate
from biped_slope_env.benchmark.suites import HELD_OUT
from biped_slope_env.env import CONDITIONS


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", action="append", default=None,
                    help="baseline, constant:PATH, schedule:PATH, selector:PATH, a train.py run "
                         "folder or SB3 model .zip, or sweep:DIR (every trial of a sweep); "
                         "repeatable, the "
                         "first is compared with every other (default: baseline)")
    ap.add_argument("--slope-set", action="append", default=None,
                    help="a named slope set (repeatable; default: paper)")
    ap.add_argument("--terrain", action="append", default=None,
                    help='a custom ground "x_start:angle_deg,..." (repeatable)')
    ap.add_argument("--episodes", type=int, default=None,
                    help="episodes per slope set (default: 12; 1 for paper, flat and custom "
                         "grounds with --exact)")
    ap.add_argument("--steps", type=int, default=DEFAULT_STEPS,
                    help="course length in steps: an episode succeeds when it lands this many "
                         "without falling (default: %(default)s, about 1.0 m)")
    ap.add_argument("--condition", action="append", default=None, metavar="NAME=VALUE",
                    help="fix a task condition for every episode, e.g. step_period_s=1.2 or "
                         "payload_kg=3 (repeatable; names: "
                         + ", ".join(CONDITIONS) + "); it overrides a set's own")
    ap.add_argument("--exact", action="store_true",
                    help="walk the named terrains exactly, without the per-episode nuisances "
                         "(terrain jitter and friction; benchmark.PERTURBATION) that make "
                         "repeated episodes independent draws")
    ap.add_argument("--seed", type=int, default=0, help="seed of the episodes (default: 0)")
    ap.add_argument("--out", default="results", help="output folder (default: %(default)s)")
    ap.add_argument("--workers", type=int, default=1,
                    help="parallel processes, each loading the policies itself (default: 1)")
    ap.add_argument("--address", default=None, metavar="ADDR",
                    help="run the episodes as Ray tasks on an existing cluster (e.g. "
                         "HEAD_IP:6379, or auto); the results are episode for episode those of "
                         "--workers N. Needs the sweep extra (Ray), and the project installed "
                         "on every node")
    ap.add_argument("--video", action="store_true",
                    help="write episode.mp4 of the first episode of the first policy "
                         "(headless: set MUJOCO_GL=egl)")
    ap.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    ap.add_argument("--resume", action="store_true",
                    help="continue the interrupted walk in --out from its episodes.partial.json "
                         "(the same command otherwise: other policies, episodes or model files "
                         "are refused)")
    ap.add_argument("--final", action="store_true",
                    help="the policies are final: needed to walk final, the held-out suite, "
                         "which is walked once per shipped policy (recorded in manifest.json "
                         "and the ledger)")
    ap.add_argument("--ledger", default=str(LEDGER), metavar="PATH",
                    help="the held-out ledger: every policy's walk of final, by a fingerprint "
                         "of its files; a policy with a complete walk there is refused "
                         "(default: %(default)s)")
    args = ap.parse_args(argv)
    held = [n for n in args.slope_set or [] if n in HELD_OUT]
    if held and not args.final:
        ap.error(f"{held[0]} is walked once, by final policies: pass --final (develop on val, "
                 "dev or dev2)")
    if args.episodes is not None and args.episodes < 1:
        ap.error("--episodes must be >= 1")
    if not 1 <= args.steps <= 100:
        ap.error("--steps must be in [1, 100]")
    if args.workers < 1:
        ap.error("--workers must be >= 1")
    return args


def main(argv=None) -> int:
    args = vars(parse_args(argv))
    return evaluate(EvaluateArgs(**args, command=["evaluate.py",
                                                   *(sys.argv[1:] if argv is None else argv)]))


if __name__ == "__main__":
    sys.exit(main())
