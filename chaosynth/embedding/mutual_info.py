"""Time-delayed mutual information and the choice of the delay tau.

Histogram estimator in the style of Fraser & Swinney / TISEAN ``mutual``: every
series is rescaled to [0, 1] and cut into ``bins`` equal-width boxes; the joint
histogram of ``(x_t, x_{t+lag})`` gives ``I(lag)`` in nats.  All series are
processed together with one ``bincount`` per lag, with no Python loop over series.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.validation import as_series

#: Names of the rules that can choose a lag (reported per series).
LAG_RULES = ("first-minimum", "mi-decay", "constant")


def default_bins(n_samples: int) -> int:
    """Number of histogram boxes for a series of ``n_samples``.

    16 boxes (TISEAN's default) once there are >= 1,024 samples; fewer for short
    series, ``max(4, sqrt(n/4))``, so that the estimator's bias (~ (B-1)^2 / 2n
    nats) stays below the structure it measures.
    """
    return int(np.clip(np.sqrt(n_samples / 4.0), 4, 16))


def _as_batch(x: ArrayLike, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=np.float64) if not isinstance(x, np.ndarray) else x
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2:
        raise ParameterError(f"{name}: expected shape (n_series, n_samples), got {np.shape(x)}")
    return as_series(arr.T, name, min_length=3).T


def quantize(x: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Box index of every sample, per series rescaled to [0, 1].

    Returns
    -------
    q : np.ndarray [shape=(N, T)] of int
    constant : np.ndarray [shape=(N,)] of bool
        Series whose range is zero (all samples in box 0).
    """
    lo = x.min(axis=1, keepdims=True)
    rng = x.max(axis=1, keepdims=True) - lo
    constant = rng[:, 0] <= 1e-12 * np.maximum(1.0, np.abs(lo[:, 0]))
    scale = np.where(constant[:, None], 1.0, rng)
    q = np.floor((x - lo) / scale * bins).astype(np.int64)
    np.clip(q, 0, bins - 1, out=q)
    return q, constant


def delayed_mutual_information(x: ArrayLike, max_lag: int, *, bins: int | None = None) -> np.ndarray:
    """Mutual information between ``x_t`` and ``x_{t+lag}`` for lags ``0..max_lag``.

    Parameters
    ----------
    x : np.ndarray [shape=(N, T)] or [shape=(T,)]
        N series of T samples each.
    max_lag : int
        Largest lag, ``1 <= max_lag <= T - 2``.
    bins : int, optional
        Boxes per axis; default :func:`default_bins` of T.

    Returns
    -------
    mi : np.ndarray [shape=(N, max_lag + 1)]
        ``mi[:, 0]`` is the entropy of the binned series; constant series give 0.
    """
    x = _as_batch(x, "x")
    n, t = x.shape
    max_lag = int(max_lag)
    if not 1 <= max_lag <= t - 2:
        raise ParameterError(f"max_lag: must be between 1 and {t - 2} for series of {t} samples, got {max_lag}")
    b = default_bins(t) if bins is None else int(bins)
    if b < 2:
        raise ParameterError(f"bins: must be >= 2, got {bins}")
    q, _ = quantize(x, b)
    offs = (np.arange(n, dtype=np.int64) * b * b)[:, None]
    out = np.empty((n, max_lag + 1))
    for lag in range(max_lag + 1):
        a = q[:, : t - lag]
        c = q[:, lag:]
        m = t - lag
        joint = np.bincount((offs + a * b + c).ravel(), minlength=n * b * b).reshape(n, b, b) / m
        pa = joint.sum(axis=2)
        pc = joint.sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = joint / (pa[:, :, None] * pc[:, None, :])
            terms = np.where(joint > 0, joint * np.log(np.where(joint > 0, ratio, 1.0)), 0.0)
        out[:, lag] = terms.sum(axis=(1, 2))
    np.maximum(out, 0.0, out=out)
    return out


@dataclass(frozen=True)
class LagChoice:
    """Chosen lags and the rule that chose each.

    Attributes
    ----------
    lags : np.ndarray [shape=(N,)] of int
    rules : np.ndarray [shape=(N,)] of str
        One of :data:`LAG_RULES`.
    """

    lags: np.ndarray
    rules: np.ndarray
    minima: np.ndarray | None = None


def noise_floor(n_samples: int, bins: int) -> float:
    """Bias of the histogram MI estimator for independent samples, ``(B-1)^2 / 2n`` nats."""
    return (bins - 1) ** 2 / (2.0 * n_samples)


def noise_sd(n_samples: int, bins: int) -> float:
    """Standard deviation of the histogram MI estimator for independent samples.

    ``2 n I`` is then chi-squared with ``(B-1)^2`` degrees of freedom, so ``I``
    has mean :func:`noise_floor` and standard deviation ``(B-1) / (sqrt(2) n)``
    nats: differences between lags smaller than a few of these are not resolved
    by the estimator.
    """
    return float((bins - 1) / (np.sqrt(2.0) * n_samples))


def choose_lag(
    mi: np.ndarray,
    *,
    n_samples: int | None = None,
    bins: int | None = None,
    min_rise: float = 0.002,
    floor_factor: float = 1.5,
    decay: float = np.e,
    flat_tol: float = 2.0,
    flat_frac: float = 0.05,
) -> LagChoice:
    """Pick a lag per series from its mutual-information curve.

    Rules, in order:

    1. ``first-minimum``: the first lag ``L >= 1`` with ``I(L-1) > I(L) <= I(L+1)``
       that is a *real* minimum: it lies above the estimator's noise floor
       (``floor_factor`` times :func:`noise_floor`, when ``n_samples`` is given),
       and the curve rises after it by at least ``min_rise`` times its range
       ``I(1) - min I`` before falling below ``I(L)`` again.  The dips of a curve
       that only decays into the noise floor (Hénon x) fail this test.
       A minimum at the end of a flat bottom is then moved to the *earliest*
       lag ``L' <= L`` with ``I(L') <= I(L) + band``, ``band = flat_tol`` times
       the estimator's noise (:func:`noise_sd`): lags whose
       information the estimator cannot tell apart from the minimum's are
       equally good by this criterion, and the shortest keeps the delay vector
       short (measured on Lorenz x: lag 17 instead of 20, 7x lower one-step
       error; BENCHMARKS.md).  The band is at most ``flat_frac`` of the
       curve's fall ``I(1) - min I``: a bottom is flat relative to the depth
       of the curve, and on short noisy curves (100-frame pixel series, whose
       noise band is 10-40% of the fall) the rule stays near the strict
       minimum.  Needs ``n_samples``; ``flat_tol=0`` is the strict first
       minimum.
    2. ``mi-decay``: otherwise the first lag where ``I(L) <= I(0) / decay``
       (the 1/e rule applied to mutual information), or the last lag.
    3. ``constant``: a constant series gets lag 1.

    Parameters
    ----------
    mi : np.ndarray [shape=(N, L + 1)]
        Output of :func:`delayed_mutual_information`.
    n_samples, bins : int, optional
        Length of the series and boxes used, for the noise-floor test
        (``bins`` defaults to :func:`default_bins`).
    min_rise, floor_factor, decay : float
        Rule 1's rise and noise-floor tests and rule 2's decay factor.
    flat_tol : float
        Width of the flat-bottom band in units of :func:`noise_sd`.
    flat_frac : float
        Cap of the band as a fraction of the curve's fall.

    Returns
    -------
    LagChoice
        ``minima`` holds the strict first minimum of every ``first-minimum``
        series (its chosen lag, or later on a flat bottom); 0 elsewhere.
    """
    mi = np.atleast_2d(np.asarray(mi, dtype=np.float64))
    n, width = mi.shape
    if width < 3:
        raise ParameterError(f"mi: needs lags 0..2 at least, got shape {mi.shape}")
    lags = np.ones(n, dtype=np.int64)
    rules = np.full(n, "constant", dtype=object)
    cur = mi[:, 1:]  # lags 1..L
    rng = cur[:, :1] - cur.min(axis=1, keepdims=True)
    constant = mi[:, 0] <= 1e-12
    floor = 0.0
    tol = 0.0
    if n_samples is not None:
        b = default_bins(n_samples) if bins is None else bins
        floor = floor_factor * noise_floor(n_samples, b)
        tol = float(flat_tol) * noise_sd(n_samples, b)
    minima = np.zeros(n, dtype=np.int64)
    is_min = np.zeros_like(cur, dtype=bool)
    is_min[:, 1:-1] = (cur[:, :-2] > cur[:, 1:-1]) & (cur[:, 1:-1] <= cur[:, 2:])
    # Rise after each candidate: the running max of the curve after L, up to the
    # first point that falls below I(L) again (evaluated per candidate).
    found = np.zeros(n, dtype=bool)
    for j in range(1, cur.shape[1] - 1):
        cand = is_min[:, j] & ~found & ~constant
        if not cand.any():
            continue
        rows = np.flatnonzero(cand)
        after = cur[rows, j + 1 :]
        below = after < cur[rows, j : j + 1]
        first_below = np.where(below.any(axis=1), below.argmax(axis=1), after.shape[1])
        mask = np.arange(after.shape[1])[None, :] < first_below[:, None]
        peak = np.where(mask, after, -np.inf).max(axis=1)
        ok = ((peak - cur[rows, j]) >= min_rise * rng[rows, 0]) & (cur[rows, j] > floor)
        good = rows[ok & (rng[rows, 0] > 0)]
        minima[good] = j + 1
        if tol > 0 and good.size:
            # earliest lag whose information is within the band of the minimum's
            band = np.minimum(tol, flat_frac * rng[good])  # (g, 1)
            inside = cur[good, : j + 1] <= cur[good, j : j + 1] + band
            lags[good] = np.argmax(inside, axis=1) + 1
        else:
            lags[good] = j + 1
        rules[good] = "first-minimum"
        found[good] = True
    rest = ~found & ~constant
    if rest.any():
        thr = mi[rest, 0:1] / decay
        hit = cur[rest] <= thr
        lags[rest] = np.where(hit.any(axis=1), hit.argmax(axis=1) + 1, cur.shape[1])
        rules[rest] = "mi-decay"
    return LagChoice(lags=lags, rules=rules.astype(str), minima=minima)
