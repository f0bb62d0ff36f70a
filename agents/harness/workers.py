"""Worker processes that cannot deadlock, and jobs mapped over them, here or on a Ray cluster.

Forking a process that already runs threads copies its locks in whatever state they are in, and
a lock held by a thread that does not exist in the child is never released: torch (its
intra-op pool, taken by ``PPO.load``) and numba both start threads, so a ``fork``-started
worker of a parent that had loaded an SB3 model can hang for ever inside ``torch.nn.init``.
``forkserver`` (where the platform has it) and ``spawn`` start each worker from a fresh
single-threaded process instead; every pool and ``SubprocVecEnv`` of the project takes its
start method from here.

Workers ignore SIGINT: Ctrl-C reaches the parent alone, which stops its workers and says so in
one line (``map_jobs`` raises ``Interrupted`` with what finished). With ``address``,
``map_jobs`` runs each job as a Ray task on an existing cluster instead (Ray is the optional
``sweep`` extra): the project must be installed on every node; the checkout's ``agents/``,
``models/`` and scripts travel with the job (Ray's ``working_dir``), so relative paths to
policies resolve there as here.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

__all__ = ["START_METHOD", "process_pool", "map_jobs", "Interrupted", "ray_cluster",
           "progress_bar", "LineProgress",
           "RAY_EXCLUDES", "interrupts_raise", "exit_on_interrupt"]

START_METHOD = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"


class interrupts_raise:
    """Within it SIGINT and SIGTERM raise KeyboardInterrupt, whatever disposition the process
    inherited (nohup, a background job and some CI start it with SIGINT ignored); restored
    afterwards. Only in the main thread (a Ray Tune trial runs a command in another)."""

    def __enter__(self):
        import threading

        self._old = {}
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.signal(sig, self._raise)
        return self

    @staticmethod
    def _raise(signum, frame):
        raise KeyboardInterrupt

    def __exit__(self, *exc):
        for sig, handler in self._old.items():
            signal.signal(sig, handler)
        return False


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


# what a Ray job's working_dir leaves behind: the installed package comes from each node's own
# install (with its compiled loop), and nothing else here is needed to walk a policy
RAY_EXCLUDES = [".git", "biped_slope_env", "experiments", "docs", "tests", "runs", "results",
                "figures", "**/__pycache__", "*.egg-info", "**/*.so"]


def ray_cluster(address: str, root: str | None = None) -> dict:
    """Connect to the Ray cluster at ``address`` (once per process), with this checkout as the
    job's working_dir; what it is, for a manifest."""
    import os

    import ray

    if not ray.is_initialized():
        root = root or os.getcwd()
        ray.init(address=address, include_dashboard=False, log_to_driver=False,
                 runtime_env={"working_dir": root, "excludes": RAY_EXCLUDES})
    nodes = [n for n in ray.nodes() if n.get("Alive")]
    return {"address": address, "ray": ray.__version__, "nodes": len(nodes),
            "cpus": int(ray.cluster_resources().get("CPU", 0)),
            "node_ips": sorted({n.get("NodeManagerAddress", "") for n in nodes})}


def _ray_map(fn, jobs: list, address: str, progress, done: dict) -> None:
    import ray

    ray_cluster(address)
    task = ray.remote(num_cpus=1, max_retries=2)(fn)  # a worker lost: its job runs again
    pending = {task.remote(job): i for i, job in enumerate(jobs)}
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                done[pending.pop(ref)] = ray.get(ref)
            if progress:
                progress(len(ready))
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise


def exit_on_interrupt(main, prog: str, kept: str) -> int:
    """``main()``'s exit code; on Ctrl-C or SIGTERM (``Interrupted`` from ``map_jobs``, or a
    bare KeyboardInterrupt between maps) one line on stderr, ``prog: interrupted ...; kept``,
    and 130, the shell's code for a command stopped by SIGINT: what a command line's
    ``if __name__ == "__main__"`` returns, so that no search CLI ends on a traceback. SIGTERM
    is turned into the same stop for the whole of ``main`` (``interrupts_raise``), so a pool
    it opens itself is stopped too."""
    try:
        with interrupts_raise():
            return main()
    except KeyboardInterrupt as e:
        what = str(e) if isinstance(e, Interrupted) else "interrupted"
        print(f"{prog}: {what}; {kept}", file=sys.stderr)
        return 130


def map_jobs(fn, jobs: list, workers: int = 1, progress=None, address: str | None = None) -> list:
    """``[fn(j) for j in jobs]``, in order: in this process (``workers`` 1), a local pool, or
    as Ray tasks on the cluster at ``address``.

    ``progress`` (a callable taking the count of newly finished jobs) is called as they
    finish. On Ctrl-C or SIGTERM the workers (or tasks) are stopped and ``Interrupted``
    carries what finished, so a search killed mid-generation leaves no worker behind.
    """
    done: dict[int, object] = {}
    try:
        with interrupts_raise():
            if address is not None:
                _ray_map(fn, jobs, address, progress, done)
            elif workers == 1:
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


class LineProgress:
    """Progress for a log file (no terminal): a line on stderr every ``every_s`` seconds."""

    def __init__(self, total: int, desc: str = "jobs", every_s: float = 60.0) -> None:
        self.total, self.desc, self.every_s, self.done = total, desc, every_s, 0
        self._clock = time.monotonic
        self.start = self.last = self._clock()

    def update(self, n: int = 1) -> None:
        self.done += n
        now = self._clock()
        if now - self.last >= self.every_s and self.done < self.total:
            self.last, elapsed = now, now - self.start
            left = elapsed / self.done * (self.total - self.done)
            share = 100 * self.done / self.total
            print(f"{self.desc} {self.done:,}/{self.total:,} ({share:.0f}%), "
                  f"{elapsed / 60:.1f} min, about {left / 60:.0f} min left", file=sys.stderr,
                  flush=True)

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


def progress_bar(total: int, desc: str):
    """A tqdm bar on a terminal; in a log file (where tqdm would stay silent), a line a minute."""
    if sys.stderr.isatty():
        from tqdm import tqdm

        return tqdm(total=total, desc=desc)
    return LineProgress(total, desc)
