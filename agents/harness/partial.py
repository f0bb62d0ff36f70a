"""An interrupted walk's finished episodes, kept so that ``evaluate.py --resume`` continues it.

A walk is a list of jobs (policy, slope set, episode index, the seeded episode). When it is
interrupted, ``save_partial`` writes every finished job's record, with its index and a key of the
walk, to ``episodes.partial.json`` in the output folder. ``load_partial`` gives them back to a
run of the same walk, which then runs only the jobs left: every episode is seeded, so the
resumed walk's results are the uninterrupted walk's, episode for episode.

The key is a sha256 over the jobs as given (policy, the fingerprint of its files, set, index,
episode, whether it records a series or a video): a command that walks other policies, other
episodes or a changed model is another walk, and ``load_partial`` refuses it in one line. A
video's frames are not kept; the one episode that renders them runs again.
"""

from __future__ import annotations

import hashlib
import json
import pathlib

from biped_slope_env.fileio import atomic_write_text

__all__ = ["PARTIAL_NAME", "walk_key", "save_partial", "load_partial"]

PARTIAL_NAME = "episodes.partial.json"
FORMAT = 1


def walk_key(work: list[tuple], fingerprints: dict[str, str]) -> str:
    """The key of a walk: ``work`` as ``(policy spec, episode, series?, video?)`` per job (the
    order is the walk's), ``fingerprints`` the policies' (``policy_fingerprint``)."""
    digest = hashlib.sha256()
    for spec, episode, series, video in work:
        digest.update(repr((spec, fingerprints[spec], episode, bool(series), bool(video)))
                      .encode())
    return digest.hexdigest()


def save_partial(out: pathlib.Path, key: str, rows: dict[int, dict], n_jobs: int,
                 started: str | None = None) -> pathlib.Path:
    """Write the finished jobs' ``rows`` (job index -> record, with its policy and set) of a
    walk of ``n_jobs`` jobs, atomically; ``started`` names the ledger entries of a ``--final``
    walk. The path written."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / PARTIAL_NAME
    episodes = [{"job": i, **{k: v for k, v in row.items() if k != "frames"}}
                for i, row in sorted(rows.items())]
    atomic_write_text(path, json.dumps({"format": FORMAT, "walk": key, "jobs": n_jobs,
                                        "ledger_started": started, "episodes": episodes},
                                       indent=1))
    return path


def load_partial(out: pathlib.Path, key: str, needs_frames: set[int] = frozenset()
                 ) -> tuple[dict[int, dict], str | None]:
    """The finished jobs of the interrupted walk in ``out`` (job index -> record) and its
    ledger date; ``ValueError`` in one line if there is none or it is another walk. Jobs in
    ``needs_frames`` (a video) are left out, to run again."""
    path = out / PARTIAL_NAME
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"--resume: no interrupted walk in {out} (no {PARTIAL_NAME}); "
                         "run without --resume") from None
    except json.JSONDecodeError as e:
        raise ValueError(f"--resume: {path} is not a partial walk ({e})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"--resume: {path} is not a partial walk of this version (no format "
                         f"{FORMAT}); run without --resume")
    if data["walk"] != key:
        raise ValueError(f"--resume: {path} is another walk (other policies, episodes, model "
                         "files or options); resume with the command that started it, or run "
                         "without --resume into another --out")
    rows = {e["job"]: {k: v for k, v in e.items() if k not in ("job", "policy", "slope_set")}
            for e in data["episodes"] if e["job"] not in needs_frames}
    return rows, data.get("ledger_started")
