"""Worker processes that cannot deadlock, and jobs mapped over them (here or on a Ray cluster).

Forking a process that already runs threads copies its locks in whatever state they are in, and
a lock held by a thread that does not exist in the child is never released: torch (its
intra-op pool, taken by ``PPO.load``) and numba both start threads, so a ``fork``-started
worker of a parent that had loaded an SB3 model can hang for ever inside ``torch.nn.init``.
``forkserver`` (where the platform has it) and ``spawn`` start each worker from a fresh
single-threaded process instead; every pool and ``SubprocVecEnv`` of the project takes its
start method from here.

Workers ignore SIGINT: Ctrl-C reaches the parent alone, which stops its workers and says so in
one line (``map_jobs`` raises ``Interrupted`` with what finished).
"""

from __future__ import annotations

import multiprocessing as mp
import signal
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

__all__ = ["START_METHOD", "process_pool", "map_jobs", "Interrupted"]

START_METHOD = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class _Pool(ProcessPoolExecutor):
    """A process pool whose workers ignore SIGINT, and are stopped at once when the block that
    uses it ends in an exception (Ctrl-C included) instead of being waited for."""

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            return super().__exit__(exc_type, exc, tb)
        for p in list(getattr(self, "_processes", {}).values()):
            p.terminate()
        self.shutdown(wait=False, cancel_futures=True)
        return False


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes started with ``START_METHOD`` (never ``fork``).

    Jobs and their results must be picklable, and the job function must live in an importable
    module (a worker imports it by name).
    """
    if workers < 1:
        raise ValueError(f"workers = {workers}: must be >= 1")
    return _Pool(workers, mp_context=mp.get_context(START_METHOD), initializer=_ignore_sigint)


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during ``map_jobs``: ``done`` maps each finished job's index to its result."""

    def __init__(self, done: dict, total: int) -> None:
        super().__init__(f"interrupted: {len(done)} of {total} jobs done")
        self.done, self.total = done, total


def map_jobs(fn, jobs: list, workers: int = 1, progress=None) -> list:
    """``[fn(j) for j in jobs]``, in order, in this process (``workers`` 1) or a local pool.

    ``progress`` (a callable taking the count of newly finished jobs) is called as they
    finish. On Ctrl-C the workers are stopped and ``Interrupted`` carries what finished.
    """
    done: dict[int, object] = {}
    try:
        if workers == 1:
            for i, job in enumerate(jobs):
                done[i] = fn(job)
                if progress:
                    progress(1)
        else:
            with process_pool(workers) as pool:
                pending = {pool.submit(fn, job): i for i, job in enumerate(jobs)}
                while pending:
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        done[pending.pop(fut)] = fut.result()
                    if progress:
                        progress(len(finished))
    except KeyboardInterrupt:
        raise Interrupted(done, len(jobs)) from None
    return [done[i] for i in range(len(jobs))]
