"""Worker processes that cannot deadlock: one start method for every pool the project opens.

Forking a process that already runs threads copies its locks in whatever state they are in,
and a lock held by a thread that does not exist in the child is never released. torch (its
intra-op pool, taken by ``PPO.load``) and numba both start threads, so a ``fork``-started
worker of a parent that had loaded an SB3 model hung for ever inside ``torch.nn.init``
(issue 11: ``evaluate.py --workers 2`` with nine policies, both workers at 0% CPU, their stacks
ending in ``orthogonal_`` inside ``PPO.load``). ``forkserver`` (where the platform has it) and
``spawn`` start each worker from a fresh single-threaded process instead; this is also what
SB3's ``SubprocVecEnv`` picks by default, and what ``agents/ppo.py`` asks for by name.

Every pool of the project (``evaluate.py``, ``agents/constant.py``, the benchmark scripts) and
every ``SubprocVecEnv`` (``train.py``) takes its start method from here.
"""

from __future__ import annotations

import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor

__all__ = ["START_METHOD", "process_pool"]

START_METHOD = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes started with ``START_METHOD`` (never ``fork``).

    Jobs and their results must be picklable, and the job function must live in an importable
    module (a worker imports it by name).
    """
    if workers < 1:
        raise ValueError(f"workers = {workers}: must be >= 1")
    return ProcessPoolExecutor(workers, mp_context=mp.get_context(START_METHOD))
