"""The results tables again, from stored episodes: several ``evaluate.py`` runs as one.

    python -m agents.harness.merge results/dev_change/episodes.json \\
        results/dev_contenders/episodes.json --first ppo:s2/best_model \\
        --out results/dev_shipped

Why: a suite is walked once per policy, often in separate runs (the contenders once, each new
learned policy later), yet the tables a reader wants compare them all on the same episodes. Each
row is rebuilt from its episodes (``stats.aggregate``), paired as ``evaluate.py`` pairs them
(``report.add_paired``: against ``--first``, within cells), and written by
``report.write_results``: ``results.md`` holds the paired table and the per-family and per-cell
tables. Nothing is walked again.

A policy in two files, an unknown ``--first``, or policies of one set on different episodes
(``paired_success`` checks the seeds) is a one-line error with exit code 2.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

from .report import add_paired, write_results
from .stats import aggregate

__all__ = ["join_episodes", "read_episodes", "merge_rows"]


def join_episodes(files: list[list[dict]], labels: list[str] | None = None) -> list[dict]:
    """Several ``episodes.json`` contents as one list (``ValueError`` if a policy is in two:
    its rows would mix two runs). ``labels`` name the files in the message."""
    labels = labels or [f"file {i + 1}" for i in range(len(files))]
    episodes, owner = [], {}
    for i, records in enumerate(files):  # by position: the same file given twice is two
        for name in dict.fromkeys(e["policy"] for e in records):
            if owner.setdefault(name, i) != i:
                raise ValueError(f"policy {name!r} is in two of the files ({labels[owner[name]]} "
                                 f"and {labels[i]}): rename one run's policy, or give it once")
        episodes += records
    return episodes


def read_episodes(paths: list[str]) -> list[dict]:
    """``join_episodes`` of ``episodes.json`` files on disk."""
    return join_episodes([json.loads(pathlib.Path(f).read_text()) for f in paths],
                         [str(f) for f in paths])


def merge_rows(files: list[list[dict]], first: str | None = None) -> tuple[list[dict], list[dict]]:
    """(rows, episodes) of several ``episodes.json`` contents: one row per (policy, set),
    ``first``'s rows first, paired with each other on each set."""
    episodes = join_episodes(files)
    names = list(dict.fromkeys(e["policy"] for e in episodes))
    if first is not None:
        if first not in names:
            raise ValueError(f"--first {first!r} is not among the files' policies: "
                             f"{', '.join(names)}")
        names.remove(first)
        names.insert(0, first)
    rows = []
    for name in names:
        for set_name in dict.fromkeys(e["slope_set"] for e in episodes if e["policy"] == name):
            recs = [e for e in episodes if e["policy"] == name and e["slope_set"] == set_name]
            rows.append(aggregate(name, set_name, recs) | {"records": recs})
    add_paired(rows)
    return rows, episodes


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("episodes", nargs="+", help="episodes.json files written by evaluate.py")
    ap.add_argument("--first", default=None, metavar="POLICY",
                    help="the policy every other is paired against (default: the first file's "
                         "first)")
    ap.add_argument("--out", required=True, help="folder for results.md and the others")
    args = ap.parse_args(argv)
    try:
        rows, episodes = merge_rows([read_episodes(args.episodes)], args.first)
    except FileNotFoundError as e:
        print(f"error: no such episodes file: {e.filename}", file=sys.stderr)
        return 2
    except KeyError as e:
        print(f"error: an episode record has no {e}: not an evaluate.py episodes.json",
              file=sys.stderr)
        return 2
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    argv_used = ["python -m agents.harness.merge",
                 *(sys.argv[1:] if argv is None else argv)]
    for path in write_results(out, rows, episodes, argv_used, None):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
