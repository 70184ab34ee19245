"""The local process pool for per-patch work, and the lifetime of its workers.

:func:`chaosynth.backends.make_executor` (also importable from here) chooses
between it, the in-process :class:`~chaosynth.executors.SerialExecutor` and a
dask cluster (:mod:`chaosynth.distributed`).  Workers pin BLAS to one thread
(:func:`~chaosynth.executors.pin_blas_threads`): with two cores, two workers of
two BLAS threads each ran a patch 2-3x slower than one thread each.

Pool workers never outlive their parent: on Linux they ask the kernel for
SIGKILL when the parent dies (``prctl(PR_SET_PDEATHSIG)``), and everywhere a
watch thread exits the worker once its parent process is gone.  They ignore
SIGINT (the parent handles Ctrl-C and ends them with :func:`terminate_workers`)
and take the default action for SIGTERM and SIGHUP.

This module imports only the ground floor (:mod:`chaosynth.executors`,
:mod:`chaosynth.errors`), never :mod:`chaosynth.distributed`.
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
from collections.abc import Callable

# Re-exported: their home is the ground floor, chaosynth.executors.
from chaosynth.executors import SerialExecutor, default_jobs, pin_blas_threads

__all__ = [
    "PARENT_POLL_SECONDS",
    "ProcessPool",
    "SerialExecutor",
    "default_jobs",
    "pin_blas_threads",
    "process_pool",
    "terminate_workers",
    "worker_init",
]

# A forked worker inherits the parent's unreachable-but-uncollected objects, and its
# garbage collector frees them there.  For a PyAV codec context with FFmpeg's slice
# threads that means pthread_cond_destroy on a condition variable whose waiters were
# threads of the parent: the worker hangs for ever (seen in batch -j 2 after earlier
# encodes in the same process).  Collecting in the parent just before every fork
# frees such objects where their threads exist.
os.register_at_fork(before=gc.collect)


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


class ProcessPool(cf.ProcessPoolExecutor):
    """A ``ProcessPoolExecutor`` that says how many workers it has.

    Attributes
    ----------
    max_workers : int
        Its worker processes (read by :func:`chaosynth.executors.bounded_map`
        to size how many tasks it keeps in flight).
    """

    def __init__(self, max_workers: int, **kwargs):
        super().__init__(max_workers=max_workers, **kwargs)
        self.max_workers = int(max_workers)


def process_pool(jobs: int) -> tuple[ProcessPool, Callable[[], None]]:
    """A started pool of ``jobs`` worker processes (BLAS pinned to one thread each), and its closer.

    The workers are started here, from the calling thread: ``PR_SET_PDEATHSIG``
    follows the thread that forks, so it is asked for only when this is the
    main thread (which lives as long as the process).
    """
    main = threading.current_thread() is threading.main_thread()
    ex = ProcessPool(max_workers=jobs, initializer=worker_init, initargs=(1, os.getpid(), main))
    _POOLS.add(ex)
    try:
        ex.submit(int).result()  # start the workers now, from this thread
    except BaseException:
        terminate_workers()
        ex.shutdown(wait=False, cancel_futures=True)
        raise
    return ex, lambda: ex.shutdown(wait=True, cancel_futures=True)


def __getattr__(name: str):
    # make_executor chooses between this pool and dask, so it lives above both (chaosynth.backends);
    # it is still importable from here, looked up only when asked for.
    if name == "make_executor":
        from chaosynth.backends import make_executor

        return make_executor
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
