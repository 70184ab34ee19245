"""Executors for per-patch work: serial, a process pool, or a dask.distributed cluster.

All are ``concurrent.futures.Executor`` objects, so the driver code is the same.
Workers pin BLAS to one thread (threadpoolctl): with two cores, two workers of
two BLAS threads each ran a patch 2-3x slower than one thread each.

Pool workers never outlive their parent: on Linux they ask the kernel for
SIGKILL when the parent dies (``prctl(PR_SET_PDEATHSIG)``), and everywhere a
watch thread exits the worker once its parent process is gone.  They ignore
SIGINT (the parent handles Ctrl-C and ends them with :func:`terminate_workers`)
and take the default action for SIGTERM and SIGHUP.
"""

from __future__ import annotations

import concurrent.futures as cf
import ctypes
import gc
import os
import signal
import sys
import threading
import time
import weakref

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


_PR_SET_PDEATHSIG = 1
PARENT_POLL_SECONDS = 0.5
_POOLS: weakref.WeakSet[cf.ProcessPoolExecutor] = weakref.WeakSet()


def _watch_parent(parent_pid: int) -> None:
    while True:
        time.sleep(PARENT_POLL_SECONDS)
        if os.getppid() != parent_pid:
            os._exit(1)


def worker_init(blas_threads: int, parent_pid: int, deathsig: bool) -> None:
    """Initializer of pool workers: signals, death with the parent, BLAS threads."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_DFL)  # not the parent's Python handlers, inherited by fork
    if deathsig and sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (AttributeError, OSError):  # pragma: no cover - no prctl: the watch thread remains
            pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), name="chaosynth-parent-watch", daemon=True).start()
    pin_blas_threads(blas_threads)


def terminate_workers() -> None:
    """Send SIGTERM to the workers of every live process pool (called on a signal)."""
    for ex in list(_POOLS):
        for proc in list((getattr(ex, "_processes", None) or {}).values()):
            try:
                proc.terminate()
            except Exception:  # noqa: BLE001 - already gone
                pass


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
    jobs = min(jobs, default_jobs())  # more processes than cores only adds overhead (the CLI says so)
    if jobs == 1:
        ex = SerialExecutor()
        return ex, ex.shutdown
    # PR_SET_PDEATHSIG follows the thread that forks: the workers are started here,
    # and asked for it only when this is the main thread (which lives as long as the process).
    main = threading.current_thread() is threading.main_thread()
    ex = cf.ProcessPoolExecutor(max_workers=jobs, initializer=worker_init, initargs=(1, os.getpid(), main))
    _POOLS.add(ex)
    try:
        ex.submit(int).result()  # start the workers now, from this thread
    except BaseException:
        terminate_workers()
        ex.shutdown(wait=False, cancel_futures=True)
        raise
    return ex, lambda: ex.shutdown(wait=True, cancel_futures=True)
