"""The ground floor of execution: what every executor-taking pipeline and every backend share.

- :class:`SerialExecutor`: runs tasks in the calling thread (``--jobs 1``).
- :func:`pin_blas_threads`: one BLAS/OpenMP thread per worker (threadpoolctl).
- :func:`default_jobs`: the cores this process may run on.
- :func:`bounded_map`: ``fn(task)`` over lazily built tasks on any
  ``concurrent.futures`` executor, results in task order, a bounded number in
  flight, a failed task turned into a one-line error (:func:`task_failure`).

This module imports nothing of chaosynth but :mod:`chaosynth.errors`: the
backends (:mod:`chaosynth.parallel` for the process pool,
:mod:`chaosynth.distributed` for dask) and the pipelines import it, never
the other way round.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
from collections import deque
from collections.abc import Callable, Hashable, Iterable, Iterator
from typing import Any, TypeVar

from chaosynth.errors import ChaosynthError

T = TypeVar("T")
R = TypeVar("R")

#: Tasks kept in flight per worker by :func:`bounded_map`: enough to hide a slow
#: task, few enough that neither the tasks (each patch's pixels) nor the
#: finished results waiting for their turn in task order pile up in memory.
IN_FLIGHT_PER_WORKER = 8


def pin_blas_threads(n: int = 1) -> None:
    """Limit BLAS/OpenMP pools of this process to ``n`` threads."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=n)


def default_jobs() -> int:
    """Cores this process may run on (its CPU affinity; ``os.cpu_count()`` where there is none)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


class SerialExecutor(cf.Executor):
    """Runs tasks in the calling thread, in submission order (each at its ``submit``).

    Attributes
    ----------
    max_workers : int
        Always 1.
    """

    max_workers = 1

    def submit(self, fn: Callable[..., T], /, *args: Any, **kwargs: Any) -> cf.Future[T]:
        """Run ``fn(*args, **kwargs)`` now; returns a done future holding its result or exception."""
        fut: cf.Future = cf.Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - delivered through the future
            fut.set_exception(exc)
        return fut

    def map(
        self, fn: Callable[..., T], *iterables: Iterable[Any], timeout: float | None = None, chunksize: int = 1
    ) -> Iterator[T]:
        """Lazy built-in ``map`` in the calling thread (``timeout`` and ``chunksize`` are ignored)."""
        return map(fn, *iterables)


class TaskError(ChaosynthError):
    """A task failed for good (its worker raised, or died more times than allowed).

    :class:`chaosynth.texture.pipeline.PatchError` is this class.
    """


def describe_failure(exc: BaseException) -> str:
    """Why a task failed, on one line of at most about 200 characters."""
    name = type(exc).__name__
    if name == "KilledWorker":
        return "the workers running it died every time it was tried (dask KilledWorker)"
    if name == "BrokenProcessPool":
        return "a worker process died (BrokenProcessPool)"
    msg = " ".join(str(exc).split())
    if len(msg) > 200:
        msg = msg[:197] + "..."
    return f"{name}: {msg}" if msg else name


def task_failure(where: str, exc: BaseException) -> ChaosynthError:
    """The one-line error for a task that failed: ``where`` (which task), then why.

    A :class:`ChaosynthError` raised by the task (e.g. a clip too short to
    embed) keeps its class, so callers that catch ``InputError`` still do;
    anything else (a bug, a dead worker) becomes a :class:`TaskError`.

    Parameters
    ----------
    where : str
        Names the task, e.g. ``"patch 4 (rows 15:40, columns 15:40)"``.
    exc : BaseException
        What the task (or its executor) raised.

    Returns
    -------
    ChaosynthError
        To be raised ``from exc``.
    """
    if isinstance(exc, ChaosynthError):
        try:
            return type(exc)(f"{where}: {exc}")
        except Exception:  # pragma: no cover - an exception class with another signature
            return TaskError(f"{where}: {exc}")
    return TaskError(f"{where} failed: {describe_failure(exc)}")


def executor_workers(executor: cf.Executor) -> int:
    """How many tasks ``executor`` runs at once, to size what :func:`bounded_map` keeps in flight.

    Read from its public ``max_workers`` (chaosynth's executors all have one:
    :class:`SerialExecutor`, the process pool of :func:`chaosynth.parallel.make_executor`,
    :class:`chaosynth.distributed.DaskExecutor`).  The standard library's
    ``ProcessPoolExecutor`` and ``ThreadPoolExecutor`` say it only in their
    private ``_max_workers`` (set by their constructor since Python 3.2, with
    no public equivalent); for those two classes, and only for them, that
    attribute is read.  Any other executor counts as :func:`default_jobs`
    workers.  The number only bounds memory and latency: results never depend on it.
    """
    n = getattr(executor, "max_workers", None)
    if isinstance(n, int) and not isinstance(n, bool) and n > 0:
        return n
    if isinstance(executor, (cf.ProcessPoolExecutor, cf.ThreadPoolExecutor)):
        n = getattr(executor, "_max_workers", None)  # no public way for the stdlib pools
        if isinstance(n, int) and n > 0:
            return n
    return default_jobs()


def _task_label(position: int, task: Any) -> Hashable:
    return position


def _task_failed(label: Any, exc: BaseException) -> BaseException:
    return task_failure(f"task {label}", exc)


def bounded_map(
    fn: Callable[[T], R],
    tasks: Iterable[T],
    executor: cf.Executor | None = None,
    *,
    in_flight: int | None = None,
    label: Callable[[int, T], Hashable] | None = None,
    fail: Callable[[Any, BaseException], BaseException] | None = None,
) -> Iterator[R]:
    """``fn(task)`` for every task, results in task order, at most ``in_flight`` submitted ahead.

    Tasks are taken from ``tasks`` only when they are submitted, so a
    generator can build them lazily (each patch's pixels, each chunk's float64
    series) and memory stays bounded however many there are.  The order of
    the results is the order of ``tasks`` whatever the executor finishes
    first, so what a caller computes from them does not depend on the
    executor or its number of workers.

    Parameters
    ----------
    fn : callable
        Applied to each task (picklable for a process pool or dask).
    tasks : iterable
        Consumed lazily, at most ``in_flight`` ahead of the result being yielded.
    executor : concurrent.futures.Executor, optional
        Runs ``fn`` through ``submit``.  Default: in this thread, one task at
        a time, when its result is asked for.
    in_flight : int, optional
        Tasks submitted and not yet yielded, at most.  Default
        :data:`IN_FLIGHT_PER_WORKER` times :func:`executor_workers`.
    label : callable, optional
        ``label(position, task)`` names a task for ``fail`` (default: its
        0-based position in ``tasks``).  Only the label is kept while a task
        is in flight, not the task.
    fail : callable, optional
        ``fail(label, exc)`` builds the exception raised (``from exc``) when a
        task fails.  Default: :func:`task_failure` with ``"task <label>"``.

    Yields
    ------
    ``fn(task)`` for each task, in order.

    Raises
    ------
    ChaosynthError
        From ``fail`` (by default :func:`task_failure`: the task's own
        ``ChaosynthError`` class, else :class:`TaskError`).  Tasks still
        pending are cancelled first; so are they when the caller stops
        iterating early (the generator is closed).
    """
    name = _task_label if label is None else label
    failure = _task_failed if fail is None else fail
    if executor is None:
        for pos, task in enumerate(tasks):
            lab = name(pos, task)
            try:
                res = fn(task)
            except Exception as exc:
                raise failure(lab, exc) from exc
            del task
            yield res
        return
    if in_flight is None:
        in_flight = IN_FLIGHT_PER_WORKER * executor_workers(executor)
    it = enumerate(tasks)
    pending: deque[tuple[Hashable, cf.Future]] = deque()

    def submit_next() -> None:
        item = next(it, None)
        if item is not None:
            pos, task = item
            pending.append((name(pos, task), executor.submit(fn, task)))

    try:
        for _ in range(max(1, int(in_flight))):
            submit_next()
        while pending:
            lab, fut = pending.popleft()
            try:
                res = fut.result()
            except Exception as exc:
                raise failure(lab, exc) from exc
            del fut
            submit_next()
            yield res
    finally:
        for _, fut in pending:
            fut.cancel()
