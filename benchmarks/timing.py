"""Wall-time helper of the benchmarks and the peers' worker (standard library only: it runs in both venvs)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")


def best_of(fn: Callable[[], T], repeat: int = 5) -> tuple[float, T]:
    """Call ``fn()`` ``repeat`` (>= 1) times; return the shortest wall time in seconds and the last result."""
    if repeat < 1:
        raise ValueError(f"repeat: must be >= 1, got {repeat}")
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out
