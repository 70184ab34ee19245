"""The no-stall guard of the kernel model and the loop rule that sets it.

No-stall.  Iterating the kernel update from a state near the end of the
training data, the nearest neighbour is often the state's own predecessor, and
the forecast freezes at a fixed point of the update (measured: the ocean clip's
motion stopped).  The guard forbids, at each step, the training rows from
``j - window`` to ``j``, where ``j`` is the dominant neighbour (largest weight)
of the previous step.  On a trajectory that follows the training data the next
dominant neighbour is ``j + 1`` and nothing changes.  With ``memory > 1`` the
windows of the last ``memory`` dominant neighbours are all forbidden, so that a
state that has just jumped back does not flip to the rows it left; when fewer
than ``neighbours`` rows would remain, only the last window is kept.

Loop rule.  When the iterated state reaches the end of the training data it
must jump back to an earlier row of the same phase.  The nearest such row is
one period back, which turns the continuation into a one-period limit cycle
that misses the cycle-to-cycle variety of the source.  :func:`loop_settings`
chooses the window so that the jump goes back as many whole periods as the
rows hold (:func:`loop_window`), from the series' dominant period
(:func:`dominant_period`), and a memory of the embedding span plus one (the
rows left behind stay forbidden until the state's delay coordinates no longer
hold any of the history before the jump).  The kernel applies it in ``fit``
with ``loop=True``.
"""

from __future__ import annotations

import numpy as np

from chaosynth.errors import ParameterError
from chaosynth.periodicity import autocorrelation_period
from chaosynth.validation import positive_int

__all__ = ["NoStallGuard", "dominant_period", "loop_window", "loop_settings", "LOOP_PERIODS"]

#: Range (in samples) searched for the dominant period by the loop rule: 0.3 to 3 s at 120 Hz,
#: the stride of a walk in a CMU recording.
LOOP_PERIODS: tuple[float, float] = (0.3 * 120.0, 3.0 * 120.0)


class NoStallGuard:
    """Rows forbidden as neighbours at the next step of one forecast.

    Parameters
    ----------
    n_rows : int
        Candidate (training) rows of the model.
    window : int
        Rows ``j - window .. j`` are forbidden after a step whose dominant neighbour is ``j``.
    memory : int
        How many of the previous steps' dominant neighbours are remembered (>= 1).
    neighbours : int
        Neighbours used per step; at least that many rows are left admissible.

    Examples
    --------
    >>> g = NoStallGuard(100, window=2, memory=1, neighbours=3)
    >>> g.banned is None
    True
    >>> g.step(10)
    slice(8, 11, None)
    """

    def __init__(self, n_rows: int, window: int, memory: int, neighbours: int):
        self.n_rows = int(n_rows)
        self.window = int(window)
        self.memory = positive_int(memory, "memory")
        self.neighbours = int(neighbours)
        if self.window < 0:
            raise ParameterError(f"window: must be >= 0, got {self.window}")
        self.banned: slice | np.ndarray | None = None
        self._recent: list[int] = []

    @staticmethod
    def applies(n_rows: int, window: int, neighbours: int) -> bool:
        """Whether the guard can run: more rows than ``window + neighbours``."""
        return n_rows > window + neighbours

    def _last(self, j: int) -> slice:
        return slice(max(j - self.window, 0), j + 1)

    def step(self, j: int) -> slice | np.ndarray:
        """Record ``j``, the dominant neighbour of this step; return the rows forbidden at the next.

        Returns
        -------
        slice or np.ndarray [shape=(n_rows,)] bool
            A slice with ``memory == 1`` (or when the remembered windows would
            leave fewer than ``neighbours`` rows), a mask otherwise.  Also kept
            as :attr:`banned`.
        """
        j = int(j)
        if self.memory == 1:
            self.banned = self._last(j)
            return self.banned
        self._recent = (self._recent + [j])[-self.memory :]
        banned = np.zeros(self.n_rows, dtype=bool)
        for r in self._recent:
            banned[max(r - self.window, 0) : r + 1] = True
        if self.n_rows - banned.sum() < self.neighbours:  # too little left: the last one only
            self.banned = self._last(j)
        else:
            self.banned = banned
        return self.banned


def dominant_period(series: np.ndarray, periods: tuple[float, float] = LOOP_PERIODS) -> float:
    """Period (samples) of the highest autocorrelation peak within ``periods``, over the moving columns.

    Parameters
    ----------
    series : np.ndarray [shape=(T, K)]
    periods : (float, float)
        Shortest and longest period searched, in samples.

    Returns
    -------
    float
        ``nan`` when no column moves, ``T < 8``, or there is no positive peak in the range.
    """
    sd = series.std(axis=0)
    z = series[:, sd > 0]
    if z.shape[1] == 0 or len(z) < 8:
        return float("nan")
    lo, hi = periods
    return autocorrelation_period(z, 1.0, min_period=lo, max_period=hi, name="series")


def loop_window(period: float, n_rows: int) -> int | None:
    """No-stall window that makes the model's loops as long as the training rows allow.

    Forbidding jumps of less than ``(m - 1/2)`` periods, where ``m`` whole
    periods fit in the rows, sends the state back ``m`` periods (module
    docstring).  Returns None when less than one period fits, or the period is
    unknown.

    Examples
    --------
    >>> loop_window(128.0, 300)
    192
    >>> loop_window(128.0, 100) is None
    True
    """
    if not np.isfinite(period) or period <= 1:
        return None
    m = int(np.floor((n_rows - 1) / period))
    if m < 1:
        return None
    return max(2, int((m - 0.5) * period))


def loop_settings(period: float, n_rows: int, neighbours: int, span: int) -> tuple[int, int] | None:
    """``(window, memory)`` of the loop rule, or None when it does not apply.

    Parameters
    ----------
    period : float
        Dominant period of the training series, samples (:func:`dominant_period`).
    n_rows : int
        Candidate rows of the model.
    neighbours : int
    span : int
        Embedding span; the memory is ``span + 1``.

    Returns
    -------
    (int, int) or None
        None when :func:`loop_window` gives no window or the guard could not
        run with it (:meth:`NoStallGuard.applies`).
    """
    win = loop_window(period, n_rows)
    if win is None or not NoStallGuard.applies(n_rows, win, neighbours):
        return None
    return win, int(span) + 1
