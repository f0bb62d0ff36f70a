"""Which selection episodes separate checkpoints: the ones some evaluation failed.

    python -m agents.training.selection models/ppo models/ppo_seeds/s* models/ppo_parents/s* \\
        --out agents/configs/val_saturated.json

Model selection walks a fixed subset of ``val`` at every evaluation (common random numbers:
every checkpoint meets the same episodes). An episode that every checkpoint of a recipe walks
adds the same success to each of them and separates none, so skipping it costs nothing in the
choice and saves its simulation. This lists the episodes of the runs' selection subset that
every evaluation of every given run walked (their ``evaluations.npz``); a config names the
file as ``eval_skip``, and ``train.py`` walks the rest (of the same subset: the file names the
suites and the count it was derived for, and another subset skips nothing). Evidence, not a
guarantee: check the choice on the recorded runs (``same_picks``), and derive the list again
for another recipe.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

__all__ = ["eval_subset", "selection_suite", "saturated", "same_picks", "load_skip"]


def eval_subset(specs: list, n: int | None) -> list:
    """``n`` episodes of a suite spread evenly over it (its cells are in order), or all."""
    if n is None or n >= len(specs):
        return list(specs)
    return [specs[i] for i in np.linspace(0, len(specs) - 1, n).round().astype(int)]


def selection_suite(sets: list[str], n: int | None, skip: set[int] = frozenset()) -> list:
    """The episodes model selection walks: ``n`` spread over each fixed suite, in order, less
    the ``skip`` seeds."""
    from biped_slope_env.benchmark.suites import suite

    return [s for name in sets for s in eval_subset(suite(name, 1), n) if s.seed not in skip]


def _selection_suite(run: pathlib.Path) -> list:
    """The episodes a run's evaluations walked, in order (from its recorded config)."""
    import yaml

    cfg = (yaml.safe_load((run / "config.yml").read_text()) or {}).get("config", {})
    sets, n = cfg.get("eval_sets") or ["val"], cfg.get("eval_episodes")
    skip = load_skip(cfg["eval_skip"], sets, n) if cfg.get("eval_skip") else frozenset()
    return selection_suite(sets, n, skip)


def saturated(runs: list[pathlib.Path]) -> tuple[list[int], int]:
    """(seeds of the selection episodes every evaluation of every run walked, evaluations)."""
    keep, n_evals, order = None, 0, None
    for run in runs:
        specs = _selection_suite(run)
        with np.load(run / "evaluations.npz") as d:
            succ = np.asarray(d["successes"], dtype=bool)
        if succ.shape[1] != len(specs):
            raise ValueError(f"{run}: {succ.shape[1]} episodes per evaluation, its config "
                             f"names {len(specs)}")
        seeds = [s.seed for s in specs]
        if order is None:
            order = seeds
        elif seeds != order:
            raise ValueError(f"{run}: another selection subset than {runs[0]}'s")
        always = succ.all(axis=0)
        keep = always if keep is None else keep & always
        n_evals += len(succ)
    return [s for s, k in zip(order, keep, strict=True) if k], n_evals


def same_picks(runs: list[pathlib.Path], skip: set[int]) -> list[tuple[str, int, int]]:
    """For each run: (run, the evaluation chosen on every episode, the one chosen without
    ``skip``), by success first, then mean return."""
    out = []
    for run in runs:
        seeds = [s.seed for s in _selection_suite(run)]
        cols = [i for i, s in enumerate(seeds) if s not in skip]
        with np.load(run / "evaluations.npz") as d:
            succ, ret = d["successes"], d["results"]
        out.append((str(run), _pick(succ, ret, list(range(len(seeds)))),
                    _pick(succ, ret, cols)))
    return out


def _pick(succ, ret, cols) -> int:
    return max(range(len(succ)), key=lambda i: (succ[i][cols].mean(), ret[i][cols].mean()))


def load_skip(path: str | pathlib.Path, sets: list[str] | None = None,
              n: int | None = None) -> set[int]:
    """The episode seeds a skip file lists (``ValueError``, one line, for a bad file); empty
    when the file was derived for another selection subset than ``sets`` and ``n``."""
    path = pathlib.Path(path)
    try:
        data = json.loads(path.read_text())
        seeds = {int(s) for s in data["seeds"]}
        if sets is not None and (data["eval_sets"] != list(sets)
                                 or data["eval_episodes"] != n):
            return set()
        return seeds
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such eval_skip file") from None
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as e:
        raise ValueError(f"{path}: not an eval_skip file ({e}); expected "
                         '{"seeds": [...], ...}') from None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="train.py run folders of one recipe")
    ap.add_argument("--out", required=True, help="the skip file to write")
    args = ap.parse_args(argv)
    runs = [pathlib.Path(r) for r in args.runs]
    seeds, n_evals = saturated(runs)
    picks = same_picks(runs, set(seeds))
    total = len(_selection_suite(runs[0]))
    import yaml

    from biped_slope_env.fileio import atomic_write_text

    cfg = (yaml.safe_load((runs[0] / "config.yml").read_text()) or {}).get("config", {})
    atomic_write_text(args.out, json.dumps({
        "why": "selection episodes every evaluation of these runs walked: they separate no "
               "checkpoints (agents.training.selection)",
        "eval_sets": cfg.get("eval_sets") or ["val"], "eval_episodes": cfg.get("eval_episodes"),
        "runs": [str(r) for r in runs], "evaluations": n_evals, "of_episodes": total,
        "same_picks": sum(a == b for _, a, b in picks), "seeds": seeds}, indent=1) + "\n")
    print(f"{len(seeds)} of {total} episodes walked at all {n_evals} evaluations of "
          f"{len(runs)} runs; without them {sum(a == b for _, a, b in picks)} of {len(runs)} "
          f"runs choose the same evaluation; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
