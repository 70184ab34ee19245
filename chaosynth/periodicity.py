"""The period of a (multi-column) signal from its normalised autocorrelation.

One search for the gait period of a walk (:func:`chaosynth.mocap.gait.gait_period`,
the highest peak), the stride period of a synthesis
(:func:`chaosynth.mocap.quality.stride_period`, the first peak near the highest)
and the loop rule of the mocap model (:func:`chaosynth.mocap.pipeline.dominant_period`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.validation import positive_float

__all__ = ["autocorrelation", "autocorrelation_period"]


def _as_columns(signal: ArrayLike, name: str) -> np.ndarray:
    x = np.asarray(signal, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2 or len(x) < 4 or not np.all(np.isfinite(x)):
        raise ParameterError(f"{name}: expected a finite (T,) or (T, k) array with T >= 4, got shape {x.shape}")
    return x


def autocorrelation(signal: ArrayLike, *, name: str = "signal") -> np.ndarray | None:
    """Normalised autocorrelation at lags ``0..T-1``, averaged over the columns that move.

    Parameters
    ----------
    signal : np.ndarray [shape=(T,)] or [shape=(T, k)]
        Finite, T >= 4.  Each column's mean is removed; the (biased) sums are
        computed by FFT and divided by the lag-0 value.
    name : str
        Argument name for the error message.

    Returns
    -------
    np.ndarray [shape=(T,)] or None
        ``r[0] = 1``; None when every column is constant.

    Examples
    --------
    >>> r = autocorrelation(np.sin(2 * np.pi * np.arange(200) / 20))
    >>> int(np.argmax(r[5:30])) + 5
    20
    """
    x = _as_columns(signal, name)
    x = x - x.mean(axis=0)
    n = len(x)
    spec = np.fft.rfft(x, n=2 * n, axis=0)
    ac = np.fft.irfft(np.abs(spec) ** 2, axis=0)[:n]
    ok = ac[0] > 0
    if not np.any(ok):
        return None
    r: np.ndarray = (ac[:, ok] / ac[0, ok]).mean(axis=1)
    return r


def autocorrelation_period(
    signal: ArrayLike,
    fps: float,
    *,
    min_period: float = 0.3,
    max_period: float = 3.0,
    relative: float = 1.0,
    name: str = "signal",
) -> float:
    """Period (seconds) of the autocorrelation peak chosen between ``min_period`` and ``max_period``.

    Parameters
    ----------
    signal : np.ndarray [shape=(T,)] or [shape=(T, k)]
        With several columns their normalised autocorrelations are averaged.
    fps : float
        Samples per second.
    min_period, max_period : float
        Seconds; the peaks (local maxima with a positive value) are searched
        between these lags.
    relative : float
        The shortest-lag peak reaching ``relative`` times the highest is
        taken: 1 gives the highest peak (the first of equals); below 1 a whole
        multiple of the period that edges out the period itself (a synthesis
        repeating a two-stride loop exactly) is not reported.
    name : str
        Argument name for the error messages.

    Returns
    -------
    float
        Seconds, refined by a parabola through the peak and its neighbours;
        ``nan`` when there is no positive peak in the range, the range holds
        no lag, or the signal is constant.

    Examples
    --------
    >>> t = np.arange(600) / 120.0
    >>> round(autocorrelation_period(np.sin(2 * np.pi * t / 1.1), 120.0), 2)
    1.1
    """
    fps = positive_float(fps, "fps")
    x = _as_columns(signal, name)
    if not 0 < min_period < max_period:
        raise ParameterError(f"min_period, max_period: need 0 < min < max, got {min_period}, {max_period}")
    r = autocorrelation(x, name=name)
    if r is None:
        return float("nan")
    n = len(r)
    lo = max(1, int(np.floor(min_period * fps)))
    hi = min(n - 2, int(np.ceil(max_period * fps)))
    if hi <= lo:
        return float("nan")
    k = np.arange(lo, hi + 1)
    peaks = k[(r[k] > r[k - 1]) & (r[k] >= r[k + 1]) & (r[k] > 0)]
    if len(peaks) == 0:
        return float("nan")
    best = peaks[np.flatnonzero(r[peaks] >= relative * r[peaks].max())[0]]
    a, b, c = r[best - 1], r[best], r[best + 1]
    denom = a - 2 * b + c
    shift = 0.5 * (a - c) / denom if denom != 0 else 0.0
    return float((best + shift) / fps)
