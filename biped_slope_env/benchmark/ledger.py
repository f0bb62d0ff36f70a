"""The held-out ledger: which policies have walked ``heldout``, when, at which commit, with what.

``heldout`` judges policies once they are final, and each policy walks it once
([the benchmark](../../docs/benchmark.md#suites)). The ledger makes that checkable: a JSON list
of walks, each with the policy's name, a fingerprint of the files that define it (a changed
model is another policy), the date, the commit, the output folder and the success count.
``evaluate.py --final`` refuses a policy whose fingerprint has a complete walk in the ledger,
before any episode runs, and appends one entry per policy after its walk: complete, or
interrupted with the episodes done (an interrupted walk has seen outcomes, so it stays on
record; it does not block the walk being finished).
"""

from __future__ import annotations

import datetime
import json
import pathlib

from biped_slope_env.fileio import atomic_write_text

__all__ = ["read_ledger", "earlier_walk", "record_walks"]


def read_ledger(path: str | pathlib.Path) -> list[dict]:
    """The ledger's walks, oldest first ([] when the file does not exist yet)."""
    path = pathlib.Path(path)
    try:
        walks = json.loads(path.read_text())
    except FileNotFoundError:
        return []
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not a held-out ledger ({e})") from None
    if not isinstance(walks, list) or not all(isinstance(w, dict) and "fingerprint" in w
                                             for w in walks):
        raise ValueError(f"{path}: not a held-out ledger (expected a list of walks, each "
                         "with a fingerprint)")
    return walks


def earlier_walk(walks: list[dict], fingerprint: str) -> dict | None:
    """The complete walk of the policy with this fingerprint, if it has one."""
    return next((w for w in walks if w["fingerprint"] == fingerprint
                 and w.get("status") == "complete"), None)


def record_walks(path: str | pathlib.Path, walks: list[dict], *, commit: str | None,
                 out: str, status: str) -> None:
    """Append ``walks`` (each with ``policy``, ``spec``, ``fingerprint`` and its counts) with
    the date, commit, output folder and ``status`` ("complete" or "interrupted"); atomically."""
    path = pathlib.Path(path)
    date = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    entries = read_ledger(path) + [{**w, "status": status, "date": date, "commit": commit,
                                    "out": out} for w in walks]
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(entries, indent=2) + "\n")
