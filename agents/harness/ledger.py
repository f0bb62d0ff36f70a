"""The held-out ledger: which policies have walked a held-out suite (``suites.HELD_OUT``: the
final test suite), when, at which commit, with what.

A held-out suite judges policies once they are final, and each policy walks it once
([the benchmark](../../docs/benchmark.md#suites)). The ledger makes that checkable: a JSON list
of walks, each with the policy's name, the suite, a fingerprint of the files that define it (a
changed model is another policy), the date, the commit, the output folder and the success
count.
``evaluate.py --final`` refuses a policy whose fingerprint has a complete walk in the ledger,
before any episode runs, enters each policy's walk as started (with the commit that runs it)
before its first episode, and replaces that entry when the walk ends: complete, or interrupted
with the episodes done (an interrupted walk has seen outcomes, so it stays on record; it does
not block the walk being finished). An entry still started, with no end, is a walk cut off
where no handler ran (the machine shut down, ``SIGKILL``): the ledger shows that it began.

A complete walk's outcomes are kept beside the ledger (``outcomes_path``,
``ledger/heldout_outcomes.json``): one compact row per walk (``OUTCOME_KEYS``: policy, suite,
cell, seed, the variants' group, success, steps), which ``agents.analysis.goals`` and the
seeds' summary read, so that the one walk a policy gets is in the tree and not only in an
output folder.
"""

from __future__ import annotations

import datetime
import json
import pathlib

from biped_slope_env.fileio import atomic_write_text

__all__ = ["read_ledger", "earlier_walk", "start_walks", "record_walks", "OUTCOME_KEYS",
           "outcomes_path", "check_outcomes", "keep_outcomes"]

OUTCOME_KEYS = ("policy", "slope_set", "cell", "seed", "group", "success", "steps")


def _read_list(path: pathlib.Path, what: str) -> list:
    """A JSON list on disk ([] when the file does not exist yet); ``ValueError`` naming
    ``what`` it should have been otherwise."""
    try:
        items = json.loads(path.read_text())
    except FileNotFoundError:
        return []
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not {what} ({e})") from None
    if not isinstance(items, list):
        raise ValueError(f"{path}: not {what} (expected a list)")
    return items


def read_ledger(path: str | pathlib.Path) -> list[dict]:
    """The ledger's walks, oldest first ([] when the file does not exist yet)."""
    path = pathlib.Path(path)
    walks = _read_list(path, "a held-out ledger")
    if not all(isinstance(w, dict) and "fingerprint" in w and "suite" in w for w in walks):
        raise ValueError(f"{path}: not a held-out ledger (expected a list of walks, each "
                         "with a fingerprint and a suite)")
    return walks


def earlier_walk(walks: list[dict], fingerprint: str, suite: str) -> dict | None:
    """The complete walk of ``suite`` by the policy with this fingerprint, if it has one."""
    return next((w for w in walks if w["fingerprint"] == fingerprint and w["suite"] == suite
                 and w.get("status") == "complete"), None)


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _write(path: pathlib.Path, entries: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(entries, indent=2) + "\n")


def start_walks(path: str | pathlib.Path, walks: list[dict], *, commit: str | None,
                out: str) -> str:
    """Append ``walks`` (each with ``policy``, ``spec`` and ``fingerprint``) as started, no
    episode done yet, with the commit, output folder and the date; atomically. The date, which
    names these entries for ``record_walks``."""
    path = pathlib.Path(path)
    started = _now()
    _write(path, read_ledger(path) + [{**w, "episodes": 0, "successes": 0, "status": "started",
                                       "started": started, "date": started, "commit": commit,
                                       "out": out} for w in walks])
    return started


def record_walks(path: str | pathlib.Path, walks: list[dict], *, commit: str | None,
                 out: str, status: str, started: str) -> None:
    """The end of the walks ``start_walks`` entered at ``started``: their entries replaced by
    ``walks`` (each with ``policy``, ``spec``, ``fingerprint`` and its counts) with the date,
    commit, output folder and ``status`` ("complete" or "interrupted"); atomically."""
    path = pathlib.Path(path)
    ending = {w["fingerprint"] for w in walks}
    entries = [e for e in read_ledger(path) if not (  # this run's own started entries
        e.get("status") == "started" and e.get("started") == started and e.get("out") == out
        and e["fingerprint"] in ending)]
    _write(path, entries + [{**w, "status": status, "started": started, "date": _now(),
                             "commit": commit, "out": out} for w in walks])


def outcomes_path(ledger: str | pathlib.Path) -> pathlib.Path:
    """Where the ledger's walks keep their outcomes: ``heldout_outcomes.json`` beside it."""
    return pathlib.Path(ledger).with_name("heldout_outcomes.json")


def check_outcomes(ledger: str | pathlib.Path, names: list[str], suite: str) -> None:
    """``ValueError`` if a policy of these names has outcomes of ``suite`` kept already: two
    walks under one name would be read as one policy."""
    path = outcomes_path(ledger)
    kept = {r["policy"] for r in _read_list(path, "a file of held-out outcomes")
            if r["slope_set"] == suite}
    clash = [n for n in names if n in kept]
    if clash:
        raise ValueError(f"{path} keeps outcomes of a policy named {clash[0]} already: a "
                         "different policy needs another name (rename its folder or file)")


def keep_outcomes(ledger: str | pathlib.Path, episodes: list[dict], suite: str) -> pathlib.Path:
    """Append the rows of the held-out ``suite`` in ``episodes`` (``evaluate.py``'s per-episode
    records), cut to ``OUTCOME_KEYS``, to ``outcomes_path(ledger)``, atomically; the path."""
    path = outcomes_path(ledger)
    rows = [{k: e[k] for k in OUTCOME_KEYS if k in e} for e in episodes
            if e["slope_set"] == suite]
    check_outcomes(ledger, list(dict.fromkeys(r["policy"] for r in rows)), suite)
    path.parent.mkdir(parents=True, exist_ok=True)
    body = ",\n".join(json.dumps(r) for r in _read_list(path, "a file of held-out outcomes") + rows)
    atomic_write_text(path, f"[\n{body}\n]\n")
    return path
