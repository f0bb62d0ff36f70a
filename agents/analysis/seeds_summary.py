"""Training seeds summarised with rliable: IQM of a suite's success and probability of improvement.

    python -m agents.analysis.seeds_summary results/heldout/episodes.json [more ...] \\
        --learned "ppo:" --out results/heldout/seeds.md

``evaluate.py`` runs on one stratified suite hold the policies' episodes (several files are
read as one: seeds evaluated later join the contenders' run; a policy name may appear in one
file only). Policies whose
name contains ``--learned`` are the training seeds of one configuration (runs); every other
policy is a contender with one run. A run's score on a task is its success rate in a cell
(the tasks are the suite's cells). rliable (Agarwal et al. 2021) gives:

- the **IQM** (interquartile mean over runs × tasks) of each policy, with a stratified
  bootstrap 95% interval over runs;
- the **probability of improvement** of the learned runs over each contender: the chance that
  a random learned run beats the contender on a random cell, with its interval.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

from biped_slope_env.fileio import atomic_write_text


def score_matrices(episodes: list[dict], suite: str | None = None) -> tuple[dict, list[str]]:
    """{policy: (runs=1, cells) success rates} and the cell names."""
    eps = [e for e in episodes if e.get("cell") and (suite is None or e["slope_set"] == suite)]
    cells = list(dict.fromkeys(e["cell"] for e in eps))
    out = {}
    for name in dict.fromkeys(e["policy"] for e in eps):
        mine = [e for e in eps if e["policy"] == name]
        out[name] = np.array([[np.mean([e["success"] for e in mine if e["cell"] == c])
                               for c in cells]])
    return out, cells


def summarise(scores: dict, learned: str, reps: int = 2000, ignore: tuple = ()) -> dict:
    """``ignore``: policies whose name contains one of these are left out (another
    configuration's runs in the same files), neither learned runs nor contenders."""
    from rliable import library as rly
    from rliable import metrics

    scores = {k: v for k, v in scores.items() if not any(i in k for i in ignore)}
    runs = [k for k in scores if learned in k]
    if not runs:
        raise ValueError(f"no policy name contains {learned!r}")
    groups = {"learned": np.concatenate([scores[k] for k in runs])}
    groups |= {k: v for k, v in scores.items() if k not in runs}
    iqm, iqm_ci = rly.get_interval_estimates(groups, lambda x: np.array([metrics.aggregate_iqm(x)]),
                                             reps=reps)
    pairs = {f"learned,{k}": (groups["learned"], v) for k, v in groups.items()
             if k != "learned"}
    poi, poi_ci = rly.get_interval_estimates(pairs, metrics.probability_of_improvement,
                                             reps=reps)
    return {"runs": runs,
            "iqm": {k: [float(iqm[k][0]), *map(float, iqm_ci[k][:, 0])] for k in groups},
            "probability_of_improvement": {k.split(",", 1)[1]: [float(poi[k]),
                                                                *map(float, poi_ci[k][:, 0])]
                                           for k in pairs}}


def markdown(summary: dict) -> str:
    lines = [f"Learned runs: {', '.join(summary['runs'])}", "",
             "| policy | IQM of cell success [95% CI] |", "|---|---:|"]
    for k, (m, lo, hi) in summary["iqm"].items():
        lines.append(f"| {k} | {m:.3f} [{lo:.3f}, {hi:.3f}] |")
    lines += ["", "| learned over | probability of improvement [95% CI] |", "|---|---:|"]
    for k, (m, lo, hi) in summary["probability_of_improvement"].items():
        lines.append(f"| {k} | {m:.3f} [{lo:.3f}, {hi:.3f}] |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("episodes", nargs="+",
                    help="evaluate.py episodes.json files on one stratified suite")
    ap.add_argument("--learned", default="ppo:", help="what the learned runs' names contain")
    ap.add_argument("--ignore", action="append", default=[], metavar="TEXT",
                    help="leave out the policies whose names contain this (e.g. another "
                         "configuration's seeds in the same file); repeatable")
    ap.add_argument("--suite", default=None, help="only this set's episodes (default: all)")
    ap.add_argument("--out", default=None, help="Markdown (and .json beside it) to write")
    args = ap.parse_args(argv)
    from agents.harness.merge import read_episodes

    try:
        episodes = read_episodes(args.episodes)
    except ValueError as e:
        raise SystemExit(f"error: {e}") from None
    scores, _ = score_matrices(episodes, args.suite)
    summary = summarise(scores, args.learned, ignore=tuple(args.ignore))
    text = markdown(summary)
    print(text)
    if args.out:
        out = pathlib.Path(args.out)
        atomic_write_text(out, text)
        atomic_write_text(out.with_suffix(".json"), json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
