"""Choosing where per-task work runs: this process, a local process pool, or a dask cluster.

:func:`make_executor` is the one place that knows all three backends; the
backends themselves (:mod:`chaosynth.parallel`, :mod:`chaosynth.distributed`)
import only the ground floor (:mod:`chaosynth.executors`) and never each other.
"""

from __future__ import annotations

import concurrent.futures as cf
from collections.abc import Callable

from chaosynth.errors import ParameterError
from chaosynth.executors import SerialExecutor, default_jobs
from chaosynth.parallel import process_pool


def make_executor(jobs: int | None = None, scheduler: str | None = None) -> tuple[cf.Executor, Callable[[], None]]:
    """An executor for ``jobs`` local workers, or for a dask scheduler.

    Parameters
    ----------
    jobs : int, optional
        1 runs in-process (:class:`~chaosynth.executors.SerialExecutor`); more
        starts a process pool (:func:`chaosynth.parallel.process_pool`) of at
        most :func:`~chaosynth.executors.default_jobs` workers; default all cores.
    scheduler : str, optional
        ``"local"`` starts a dask ``LocalCluster`` with ``jobs`` workers; an
        address such as ``tcp://host:8786`` connects to a running scheduler
        (:func:`chaosynth.distributed.dask_executor`).

    Returns
    -------
    executor, closer
        A ``concurrent.futures.Executor`` and a function that shuts it (and any
        cluster it started) down.

    Raises
    ------
    ParameterError
        ``jobs`` < 1.
    """
    if scheduler:
        from chaosynth.distributed import dask_executor

        return dask_executor(scheduler, jobs)
    jobs = default_jobs() if jobs is None else int(jobs)
    if jobs < 1:
        raise ParameterError(f"jobs: must be >= 1, got {jobs}")
    jobs = min(jobs, default_jobs())  # more processes than cores only adds overhead (the CLI says so)
    if jobs == 1:
        ex = SerialExecutor()
        return ex, ex.shutdown
    return process_pool(jobs)
