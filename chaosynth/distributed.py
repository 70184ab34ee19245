"""Per-patch work on a dask.distributed cluster (the optional ``dask`` extra).

``dask_executor("local", jobs)`` starts a ``LocalCluster`` for the run: ``jobs``
worker processes (default: all cores) of one thread each, with BLAS pinned to
one thread in every worker by a worker plugin (threadpoolctl).
``dask_executor("tcp://host:8786")`` connects to a running scheduler; its
workers need chaosynth installed (they import :func:`synthesize_patch`), and
``jobs`` is ignored: the cluster decides how many workers there are.  (Workers
started by ``dask worker`` run under a nanny that already sets
``OMP_NUM_THREADS=1`` and friends; it also sets ``MALLOC_TRIM_THRESHOLD_=65536``,
which makes the per-patch work about 1.5x slower, see
:data:`LOCAL_CLUSTER_CONFIG`: start such workers with that variable unset in
the nanny's ``distributed.nanny.pre-spawn-environ``.)

Either way the caller gets a ``concurrent.futures.Executor``.  Tasks are
submitted with ``retries`` (a patch whose function raised is tried again),
and a worker that dies while running a patch is replaced and the patch
rescheduled by the scheduler itself, up to ``distributed.scheduler.allowed-failures``
times (default 3), after which its future raises ``KilledWorker`` and the
pipeline reports the patch by index and pixel box.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging

from chaosynth.errors import ChaosynthError, ParameterError

#: dask settings of the workers a ``LocalCluster`` starts.  The nanny's default
#: ``MALLOC_TRIM_THRESHOLD_=65536`` fixes glibc's mmap threshold at 128 KiB, so
#: every numpy temporary of a patch (the kNN distance rows, the embedding) is a
#: fresh mmap and page-faulted in: measured on a 320x240x100 clip, the workers
#: spent 23 s in the kernel against 2.5 s without it (39 s vs 26 s wall).
LOCAL_CLUSTER_CONFIG = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}

#: How often a patch whose task raised is resubmitted (dask ``retries=``).
DEFAULT_RETRIES = 2

INSTALL_HINT = "pip install chaosynth[dask]"


class DaskUnavailable(ChaosynthError):
    """dask.distributed is not installed, or the scheduler cannot be reached."""


def _import_distributed():
    try:
        import distributed  # noqa: F401
        from distributed import Client, LocalCluster, WorkerPlugin
    except ImportError:
        raise DaskUnavailable(
            f"--scheduler needs dask.distributed, which is not installed; {INSTALL_HINT}"
        ) from None
    return Client, LocalCluster, WorkerPlugin


def _pin_plugin(worker_plugin_base):
    class PinBLAS(worker_plugin_base):
        """Limit BLAS/OpenMP pools of each worker process to one thread."""

        name = "chaosynth-pin-blas"

        def setup(self, worker):
            from chaosynth.parallel import pin_blas_threads

            pin_blas_threads(1)

    return PinBLAS()


class DaskExecutor(cf.Executor):
    """A ``concurrent.futures.Executor`` over a ``distributed.Client``.

    Parameters
    ----------
    client : distributed.Client
    retries : int
        Passed to every ``client.submit``.

    Attributes
    ----------
    max_workers : int
        Worker threads in the cluster now (read by the pipeline to size how
        many patches it keeps in flight).
    """

    def __init__(self, client, *, retries: int = DEFAULT_RETRIES):
        self.client = client
        self.retries = int(retries)
        self._inner = client.get_executor(retries=self.retries, pure=False)

    @property
    def max_workers(self) -> int:
        try:
            return max(1, sum(self.client.nthreads().values()))
        except Exception:  # pragma: no cover - scheduler gone
            return 1

    def submit(self, fn, /, *args, **kwargs):
        import dask

        # A task is one patch or one chunk of pixel series: several MB for long
        # clips, which is by design, so dask's "large graph" warning is noise.
        with dask.config.set({"distributed.admin.large-graph-warning-threshold": "256MB"}):
            return self._inner.submit(fn, *args, **kwargs)

    def map(self, fn, *iterables, timeout=None, chunksize=1):
        return self._inner.map(fn, *iterables, timeout=timeout)

    def shutdown(self, wait=True, *, cancel_futures=False):
        self._inner.shutdown(wait=wait and not cancel_futures)


def dask_executor(scheduler: str, jobs: int | None = None, *, retries: int = DEFAULT_RETRIES,
                  connect_timeout: str | float = "10s"):
    """An executor on a dask cluster, and the function that shuts it down.

    Parameters
    ----------
    scheduler : str
        ``"local"`` for a ``LocalCluster`` started (and stopped) here, or the
        address of a running scheduler, e.g. ``tcp://host:8786``.
    jobs : int, optional
        Workers of the local cluster (default: all cores); ignored with an address.
    retries : int
        Resubmissions of a patch whose task raised.
    connect_timeout : str or float
        How long to try reaching a scheduler given by address.

    Returns
    -------
    executor, closer

    Raises
    ------
    DaskUnavailable
        dask.distributed is missing (the message says ``pip install chaosynth[dask]``)
        or the scheduler cannot be reached.
    ParameterError
        ``jobs`` < 1 or an empty address.
    """
    Client, LocalCluster, WorkerPlugin = _import_distributed()
    address = str(scheduler).strip()
    if not address:
        raise ParameterError("scheduler: give 'local' or an address such as tcp://host:8786")
    cluster = None
    if address == "local":
        from chaosynth.parallel import default_jobs

        n = default_jobs() if jobs is None else int(jobs)
        if n < 1:
            raise ParameterError(f"jobs: must be >= 1, got {n}")
        try:
            import dask

            with dask.config.set(LOCAL_CLUSTER_CONFIG):
                cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                                       silence_logs=logging.CRITICAL)
            client = Client(cluster)
        except Exception as exc:
            if cluster is not None:
                cluster.close()
            raise DaskUnavailable(f"cannot start a local dask cluster of {n} workers ({type(exc).__name__}: {exc})") from None
        try:
            client.register_plugin(_pin_plugin(WorkerPlugin), name="chaosynth-pin-blas")
        except Exception:
            client.close()
            cluster.close()
            raise
    else:
        try:
            client = Client(address, timeout=connect_timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            msg = " ".join(str(exc).split()) or type(exc).__name__
            raise DaskUnavailable(f"cannot connect to the dask scheduler at {address} ({msg})") from None
    executor = DaskExecutor(client, retries=retries)

    def close() -> None:
        try:
            executor.shutdown(wait=False, cancel_futures=True)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()

    return executor, close
