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

This module imports only the ground floor (:mod:`chaosynth.executors`,
:mod:`chaosynth.errors`), never :mod:`chaosynth.parallel`;
:func:`chaosynth.backends.make_executor` chooses between them.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import os
import re
import socket
import struct
import time
from collections.abc import Callable, Iterable, Iterator
from typing import TYPE_CHECKING, Any, TypeVar

from chaosynth.errors import ChaosynthError, ParameterError
from chaosynth.executors import default_jobs, pin_blas_threads

T = TypeVar("T")

if TYPE_CHECKING:
    from distributed import WorkerPlugin

#: dask settings of the workers a ``LocalCluster`` starts.  The nanny's default
#: ``MALLOC_TRIM_THRESHOLD_=65536`` fixes glibc's mmap threshold at 128 KiB, so
#: every numpy temporary of a patch (the kNN distance rows, the embedding) is a
#: fresh mmap and page-faulted in: measured on a 320x240x100 clip, the workers
#: spent 23 s in the kernel against 2.5 s without it (39 s vs 26 s wall).
LOCAL_CLUSTER_CONFIG = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}

#: How often a patch whose task raised is resubmitted (dask ``retries=``).
DEFAULT_RETRIES = 2

INSTALL_HINT = "pip install chaosynth[dask]"

#: Seconds to reach a scheduler given by address (TCP connect and dask handshake);
#: the environment variable ``CHAOSYNTH_SCHEDULER_TIMEOUT`` overrides it.
DEFAULT_CONNECT_TIMEOUT = 10.0
#: A dask handshake is a few hundred bytes; a larger first message is not one.
MAX_HANDSHAKE_BYTES = 1 << 20


class DaskUnavailable(ChaosynthError):
    """dask.distributed is not installed, or the scheduler cannot be reached."""


def _import_distributed():
    try:
        import distributed  # noqa: F401
        from distributed import Client, LocalCluster
    except ImportError:
        raise DaskUnavailable(f"--scheduler needs dask.distributed, which is not installed; {INSTALL_HINT}") from None
    return Client, LocalCluster


def scheduler_timeout() -> float:
    """Seconds allowed to reach a scheduler: ``CHAOSYNTH_SCHEDULER_TIMEOUT`` or :data:`DEFAULT_CONNECT_TIMEOUT`."""
    text = os.environ.get("CHAOSYNTH_SCHEDULER_TIMEOUT", "").strip()
    if not text:
        return DEFAULT_CONNECT_TIMEOUT
    try:
        val = float(text)
    except ValueError:
        val = float("nan")
    if not (0 < val < 1e6):
        raise ParameterError(f"CHAOSYNTH_SCHEDULER_TIMEOUT: expected seconds > 0, got {text!r}")
    return val


def _recv_exact(sock: socket.socket, n: int, deadline: float) -> bytes:
    buf = bytearray()
    while len(buf) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            raise TimeoutError
        sock.settimeout(left)
        chunk = sock.recv(min(n - len(buf), 65536))
        if not chunk:
            raise EOFError
        buf += chunk
    return bytes(buf)


def probe_scheduler(address: str, timeout: float) -> None:
    """Check, within ``timeout`` seconds, that a dask scheduler answers at the TCP ``address``.

    A dask listener sends its handshake (a small msgpack message after an
    8-byte length) as soon as it accepts; dask's own client waits for it with
    no time limit, and takes any 8 bytes as a length to allocate (an HTTP
    server's reply became "out of memory").  Other protocols (``tls://``,
    ``ws://``, ...) are left to dask.

    Raises
    ------
    DaskUnavailable
        Nothing answered in time, the connection failed or closed, or what
        answered is not a dask scheduler.
    """
    m = re.fullmatch(r"(?:tcp://)?(\[[^\]]+\]|[^:/\[\]]+):(\d+)/?", address)
    if m is None:
        return
    host, port = m.group(1).strip("[]"), int(m.group(2))
    deadline = time.monotonic() + timeout
    late = f"could not reach a dask scheduler at {address} within {timeout:g} s"
    try:
        with socket.create_connection((host, port), timeout=timeout) as sock:
            head = _recv_exact(sock, 8, deadline)
            (n,) = struct.unpack("Q", head)  # dask's framing: native unsigned 64-bit length
            if not 0 < n <= MAX_HANDSHAKE_BYTES:
                raise DaskUnavailable(f"{address} is not a dask scheduler (it answered, but not with a dask handshake)")
            body = _recv_exact(sock, n, deadline)
    except TimeoutError:
        raise DaskUnavailable(late) from None
    except EOFError:
        raise DaskUnavailable(
            f"{address} is not a dask scheduler (it closed the connection without a dask handshake)"
        ) from None
    except OSError as exc:
        raise DaskUnavailable(f"{late} ({exc.strerror or type(exc).__name__})") from None
    if b"pickle-protocol" not in body:
        raise DaskUnavailable(f"{address} is not a dask scheduler (it answered, but not with a dask handshake)")


def _pin_plugin() -> WorkerPlugin:
    """The worker plugin pinning BLAS threads (call after :func:`_import_distributed` succeeded)."""
    from distributed import WorkerPlugin

    class PinBLAS(WorkerPlugin):
        """Limit BLAS/OpenMP pools of each worker process to one thread."""

        name = "chaosynth-pin-blas"

        def setup(self, worker):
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
        Worker threads in the cluster now (read by
        :func:`chaosynth.executors.bounded_map` to size how many tasks it
        keeps in flight).
    """

    def __init__(self, client, *, retries: int = DEFAULT_RETRIES):
        self.client = client
        self.retries = int(retries)
        self._inner = client.get_executor(retries=self.retries, pure=False)

    @property
    def max_workers(self) -> int:
        """Worker threads in the cluster now (1 if the scheduler cannot be reached)."""
        try:
            return max(1, sum(self.client.nthreads().values()))
        except Exception:  # pragma: no cover - scheduler gone
            return 1

    def submit(self, fn: Callable[..., T], /, *args: Any, **kwargs: Any) -> cf.Future[T]:
        """Submit ``fn(*args, **kwargs)`` to the cluster; returns its future."""
        import dask

        # A task is one patch or one chunk of pixel series: several MB for long
        # clips, which is by design, so dask's "large graph" warning is noise.
        with dask.config.set({"distributed.admin.large-graph-warning-threshold": "256MB"}):
            return self._inner.submit(fn, *args, **kwargs)

    def map(
        self, fn: Callable[..., T], *iterables: Iterable[Any], timeout: float | None = None, chunksize: int = 1
    ) -> Iterator[T]:
        """Map ``fn`` over ``iterables`` on the cluster (``chunksize`` is ignored)."""
        return self._inner.map(fn, *iterables, timeout=timeout)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Shut the cluster executor down (without waiting when ``cancel_futures``)."""
        self._inner.shutdown(wait=wait and not cancel_futures)


def dask_executor(
    scheduler: str,
    jobs: int | None = None,
    *,
    retries: int = DEFAULT_RETRIES,
    connect_timeout: float | str | None = None,
) -> tuple[DaskExecutor, Callable[[], None]]:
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
    connect_timeout : float or str, optional
        Seconds to reach a scheduler given by address, handshake included
        (default :func:`scheduler_timeout`).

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
    Client, LocalCluster = _import_distributed()
    address = str(scheduler).strip()
    if not address:
        raise ParameterError("scheduler: give 'local' or an address such as tcp://host:8786")
    cluster = None
    if address == "local":
        n = default_jobs() if jobs is None else int(jobs)
        if n < 1:
            raise ParameterError(f"jobs: must be >= 1, got {n}")
        try:
            import dask

            with dask.config.set(LOCAL_CLUSTER_CONFIG):
                cluster = LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=":0",
                    silence_logs=logging.CRITICAL,
                )
            client = Client(cluster)
        except Exception as exc:
            if cluster is not None:
                cluster.close()
            raise DaskUnavailable(
                f"cannot start a local dask cluster of {n} workers ({type(exc).__name__}: {exc})"
            ) from None
        try:
            client.register_plugin(_pin_plugin(), name="chaosynth-pin-blas")
        except Exception:
            client.close()
            cluster.close()
            raise
    else:
        if connect_timeout is None:
            timeout = scheduler_timeout()
        else:
            from dask.utils import parse_timedelta

            timeout = float(parse_timedelta(connect_timeout, default="seconds"))
        probe_scheduler(address, timeout)
        try:
            client = Client(address, timeout=timeout)
        except (Exception, MemoryError) as exc:
            msg = " ".join(str(exc).split()) or type(exc).__name__
            raise DaskUnavailable(
                f"could not reach a dask scheduler at {address} within {timeout:g} s ({msg})"
            ) from None
    executor = DaskExecutor(client, retries=retries)

    def close() -> None:
        try:
            executor.shutdown(wait=False, cancel_futures=True)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()

    return executor, close
