"""Per-channel lag and dimension for a multivariate series, in one batched pass."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.embedding.fnn import (
    cao_curves,
    choose_dim_cao,
    choose_dim_fnn,
    false_nearest_neighbours,
)
from chaosynth.embedding.mutual_info import choose_lag, default_bins, delayed_mutual_information
from chaosynth.errors import ParameterError
from chaosynth.validation import as_series

DIM_METHODS = ("fnn", "cao")


@dataclass(frozen=True)
class EmbeddingEstimate:
    """Lag and dimension of every channel, with the evidence.

    Attributes
    ----------
    lags, dims : np.ndarray [shape=(C,)] of int
    lag_rules, dim_rules : np.ndarray [shape=(C,)] of str
        The rule that chose each value (see ``mutual_info.choose_lag`` and
        ``fnn.choose_dim_fnn`` / ``choose_dim_cao``), or ``"given"``.
    constant : np.ndarray [shape=(C,)] of bool
        Channels with no variation (carried, not embedded, by the predictor).
    mi : np.ndarray [shape=(C, max_lag + 1)] or None
    dim_curve : np.ndarray [shape=(C, max_dim)] or None
        FNN fractions, or Cao's E1 (one shorter).
    """

    lags: np.ndarray
    dims: np.ndarray
    lag_rules: np.ndarray
    dim_rules: np.ndarray
    constant: np.ndarray
    mi: np.ndarray | None = field(default=None, repr=False)
    dim_curve: np.ndarray | None = field(default=None, repr=False)
    dim_method: str = "fnn"


def default_max_lag(n_samples: int) -> int:
    """Largest lag examined by default: ``min(100, T // 4)``, at least 2."""
    return int(max(2, min(100, n_samples // 4)))


def _per_channel(value: ArrayLike | None, c: int, name: str) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.atleast_1d(np.asarray(value, dtype=np.int64))
    if arr.size == 1:
        arr = np.full(c, int(arr[0]))
    if arr.shape != (c,):
        raise ParameterError(f"{name}: give one value or one per channel ({c}), got {arr.size}")
    if (arr < 1).any():
        raise ParameterError(f"{name}: every value must be >= 1, got minimum {arr.min()}")
    return arr


def constant_channels(x: np.ndarray, *, rtol: float = 1e-9) -> np.ndarray:
    """Channels whose range is negligible relative to the series' overall scale."""
    rng = x.max(axis=0) - x.min(axis=0)
    scale = max(float(np.abs(x).max()), 1.0)
    constant: np.ndarray = rng <= rtol * scale
    return constant


def estimate_embedding(
    x: ArrayLike,
    *,
    lags: ArrayLike | None = None,
    dims: ArrayLike | None = None,
    max_lag: int | None = None,
    max_dim: int = 10,
    dim_method: str = "fnn",
    fnn_threshold: float = 0.05,
    cao_threshold: float = 0.1,
    theiler: ArrayLike | None = None,
    keep_curves: bool = True,
    fnn_max_ref: int | None = 128,
    flat_tol: float = 2.0,
) -> EmbeddingEstimate:
    """Choose tau_i (first minimum of mutual information) and d_i (FNN or Cao).

    Parameters
    ----------
    x : np.ndarray [shape=(T, C)]
        C channels of T samples.
    lags, dims : int or sequence of int, optional
        Fixed values (one, or one per channel) instead of estimates.
    max_lag : int, optional
        Largest lag tried; default :func:`default_max_lag`.
    max_dim : int
        Largest dimension tried.
    dim_method : {"fnn", "cao"}
    fnn_threshold : float
        FNN fraction below which a dimension is accepted.
    cao_threshold : float
        E1 within this of 1 counts as saturated.
    theiler : int, optional
        Theiler window; default each channel's lag.
    keep_curves : bool
        Return the MI and dimension curves (for plots); False saves memory
        (and lets the FNN sweep stop a series once it is below the threshold).
    fnn_max_ref : int, optional
        FNN on series of up to ``dense_limit`` samples tests at most this many
        evenly spaced reference points per series (against all points), so the
        cost grows linearly, not quadratically, with the clip length.  None
        tests every point.
    flat_tol : float
        Flat-bottom tolerance of the lag rule, in units of the MI estimator's
        noise (see :func:`chaosynth.embedding.mutual_info.choose_lag`); 0 is
        the strict first minimum.

    Returns
    -------
    EmbeddingEstimate

    Examples
    --------
    >>> import numpy as np
    >>> from chaosynth.embedding import estimate_embedding
    >>> t = np.arange(400)
    >>> x = np.stack([np.sin(2 * np.pi * t / 25), np.cos(2 * np.pi * t / 25)], axis=1)
    >>> est = estimate_embedding(x)
    >>> est.lags.tolist(), est.dims.tolist(), est.lag_rules.tolist()
    ([4, 5], [1, 2], ['first-minimum', 'first-minimum'])
    """
    x = as_series(x, "x", min_length=8)
    t, c = x.shape
    if dim_method not in DIM_METHODS:
        raise ParameterError(f"dim_method: must be one of {DIM_METHODS}, got {dim_method!r}")
    max_dim = int(max_dim)
    if max_dim < 1:
        raise ParameterError(f"max_dim: must be >= 1, got {max_dim}")
    fixed_lags = _per_channel(lags, c, "lags")
    fixed_dims = _per_channel(dims, c, "dims")
    const = constant_channels(x)
    series = np.ascontiguousarray(x.T)
    mi = None
    if fixed_lags is None:
        ml = default_max_lag(t) if max_lag is None else int(max_lag)
        if not 2 <= ml <= t - 3:
            raise ParameterError(f"max_lag: must be between 2 and {t - 3} for {t} samples, got {ml}")
        mi = delayed_mutual_information(series, ml)
        lc = choose_lag(mi, n_samples=t, bins=default_bins(t), flat_tol=flat_tol)
        lag_arr, lag_rules = lc.lags, lc.rules.astype(object)
    else:
        lag_arr, lag_rules = fixed_lags, np.full(c, "given", dtype=object)
    lag_arr = np.where(const, 1, lag_arr)
    lag_rules[const] = "constant"
    curve = None
    if fixed_dims is None:
        # Never ask for more dimensions than the series can support.
        md = max(1, min(max_dim, (t - 3) // max(int(lag_arr.min()), 1)))
        if dim_method == "fnn":
            curve = false_nearest_neighbours(
                series,
                lag_arr,
                md,
                theiler=theiler,
                stop_below=None if keep_curves else fnn_threshold,
                max_ref=fnn_max_ref,
            )
            dc = choose_dim_fnn(curve, threshold=fnn_threshold, constant=const)
        else:
            e1, _ = cao_curves(series, lag_arr, md + 1, theiler=theiler)
            curve = e1
            dc = choose_dim_cao(e1, threshold=cao_threshold, constant=const)
        dim_arr, dim_rules = dc.dims, dc.rules.astype(object)
    else:
        dim_arr, dim_rules = fixed_dims, np.full(c, "given", dtype=object)
    dim_arr = np.where(const, 1, dim_arr)
    dim_rules[const] = "constant"
    return EmbeddingEstimate(
        lags=lag_arr.astype(np.int64),
        dims=dim_arr.astype(np.int64),
        lag_rules=lag_rules.astype(str),
        dim_rules=dim_rules.astype(str),
        constant=const,
        mi=mi if keep_curves else None,
        dim_curve=curve if keep_curves else None,
        dim_method=dim_method,
    )
