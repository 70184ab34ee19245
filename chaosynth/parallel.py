"""Executors for per-patch work: serial, a process pool, or a dask.distributed cluster.

All are ``concurrent.futures.Executor`` objects, so the driver code is the same.
Workers pin BLAS to one thread (threadpoolctl): with two cores, two workers of
two BLAS threads each ran a patch 2-3x slower than one thread each.
"""

from __future__ import annotations

import concurrent.futures as cf
import gc
import os

from chaosynth.errors import ParameterError

# A forked worker inherits the parent's unreachable-but-uncollected objects, and its
# garbage collector frees them there.  For a PyAV codec context with FFmpeg's slice
# threads that means pthread_cond_destroy on a condition variable whose waiters were
# threads of the parent: the worker hangs for ever (seen in batch -j 2 after earlier
# encodes in the same process).  Collecting in the parent just before every fork
# frees such objects where their threads exist.
os.register_at_fork(before=gc.collect)


def pin_blas_threads(n: int = 1) -> None:
    """Limit BLAS/OpenMP pools of this process to ``n`` threads."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=n)


class SerialExecutor(cf.Executor):
    """Runs tasks in the calling thread, lazily, in submission order."""

    def submit(self, fn, /, *args, **kwargs):
        fut: cf.Future = cf.Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - delivered through the future
            fut.set_exception(exc)
        return fut

    def map(self, fn, *iterables, timeout=None, chunksize=1):
        return map(fn, *iterables)


def default_jobs() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


def make_executor(jobs: int | None = None, scheduler: str | None = None):
    """An executor for ``jobs`` local workers, or for a dask scheduler.

    Parameters
    ----------
    jobs : int, optional
        1 runs in-process; more starts a process pool; default all cores.
    scheduler : str, optional
        ``"local"`` starts a dask ``LocalCluster`` with ``jobs`` workers; an
        address such as ``tcp://host:8786`` connects to a running scheduler.

    Returns
    -------
    executor, closer
        A ``concurrent.futures.Executor`` and a function that shuts it (and any
        cluster it started) down.
    """
    if scheduler:
        from chaosynth.distributed import dask_executor

        return dask_executor(scheduler, jobs)
    jobs = default_jobs() if jobs is None else int(jobs)
    if jobs < 1:
        raise ParameterError(f"jobs: must be >= 1, got {jobs}")
    if jobs == 1:
        ex = SerialExecutor()
        return ex, ex.shutdown
    ex = cf.ProcessPoolExecutor(max_workers=jobs, initializer=pin_blas_threads, initargs=(1,))
    return ex, lambda: ex.shutdown(wait=True, cancel_futures=True)
