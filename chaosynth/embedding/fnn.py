"""Embedding dimension: false nearest neighbours (Kennel et al. 1992) and Cao (1997).

Both sweep the dimension d = 1..D while keeping the pairwise distances of the
delay vectors *incremental*: going from d to d+1 adds one coordinate to every
distance instead of recomputing it.  Many short series (the pixels of a patch)
are processed together as one ``(n, m, m)`` array, chunked to bound memory;
long single series (> ``dense_limit`` samples) use a kd-tree instead.

Conventions: the d-dimensional delay vector of point i is
``[x_i, x_{i+tau}, ..., x_{i+(d-1) tau}]``; the test at d needs ``x_{i+d tau}``, so
it uses points ``i < T - d tau``.  Neighbours closer in time than the Theiler
window ``|i - j| <= w`` are excluded.  Duplicate points (zero distance) never
give NaN: in the FNN test a zero-distance neighbour is false exactly when the
new coordinate differs; Cao's method skips zero-distance neighbours (as Cao
suggests) by taking the nearest neighbour at a positive distance.  Distances
below 1e-6 of the series' standard deviation count as zero.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.validation import as_series

DIM_RULES = ("fnn-threshold", "fnn-minimum", "cao-saturation", "cao-maximum", "constant", "too-short")

_CHUNK_ELEMENTS = 1_500_000  # float32 per (n, T, T) block: ~6 MB, cache-friendly
# kd-tree sweep: the first query asks for self + 1 neighbour, as a plain nearest-neighbour search would
# (on Lorenz x the nearest other point is already outside the Theiler window for over half the points),
# then 4x more for the points still without one.  Exact ties are resolved as the tree orders them.
_TREE_K0, _TREE_GROWTH = 2, 4
_TREE_BALANCED = False  # sliding-midpoint build: 40% cheaper to build, queries as fast (measured)
_FULL_CHUNK_ELEMENTS = 320_000  # the same for the flat all-points sweep: ~32 series of 100 samples (measured best)


@dataclass(frozen=True)
class DimensionCurves:
    """Per-series curves over d = 1..D.

    Attributes
    ----------
    fnn : np.ndarray [shape=(N, D)]
        Fraction of false nearest neighbours going from d to d+1 (FNN sweep), NaN
        where not computed (too few points, or stopped early).
    e1, e2 : np.ndarray [shape=(N, D)]
        Cao's E1(d) and E2(d) (Cao sweep); NaN where not computed.
    """

    fnn: np.ndarray | None = None
    e1: np.ndarray | None = None
    e2: np.ndarray | None = None


def _check(
    x: ArrayLike, lags: ArrayLike, max_dim: int, theiler: ArrayLike | None
) -> tuple[np.ndarray, np.ndarray, int, np.ndarray]:
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 1:
        x = x[None, :]
    if x.ndim != 2:
        raise ParameterError(f"x: expected shape (n_series, n_samples), got {x.shape}")
    as_series(x.T, "x", min_length=4)
    n, t = x.shape
    lags = np.broadcast_to(np.asarray(lags, dtype=np.int64), (n,)).copy()
    if (lags < 1).any():
        raise ParameterError(f"lags: must all be >= 1, got minimum {lags.min()}")
    max_dim = int(max_dim)
    if max_dim < 1:
        raise ParameterError(f"max_dim: must be >= 1, got {max_dim}")
    if theiler is None:
        th = lags.copy()
    else:
        th = np.broadcast_to(np.asarray(theiler, dtype=np.int64), (n,)).copy()
        if (th < 0).any():
            raise ParameterError("theiler: must be >= 0")
    return x, lags, max_dim, th


def _new_delta(x: np.ndarray, lag: int, d: int, pts: int | np.ndarray, nn: np.ndarray) -> np.ndarray:
    """``|x_{i+d tau} - x_{j+d tau}|`` for the reference points ``pts`` (a count or indices) and neighbours ``nn``."""
    i = np.arange(pts) if isinstance(pts, (int, np.integer)) else pts
    new_i = x[:, d * lag + i]
    new_j = np.take_along_axis(x[:, d * lag :], nn, axis=1)
    delta: np.ndarray = np.abs(new_i - new_j)
    return delta


def _fnn_fraction(
    x: np.ndarray,
    lag: int,
    d: int,
    pts: int | np.ndarray,
    nn: np.ndarray,
    dist: np.ndarray,
    scale: np.ndarray,
    rtol: float,
    atol: float,
) -> np.ndarray:
    """FNN fraction at dimension d for reference points ``pts``; ``dist`` squared distances in d dims."""
    delta = _new_delta(x, lag, d, pts, nn)
    r2 = dist  # squared distance in d dims
    # Resolution floor: distances below 1e-6 sigma are duplicates (float32
    # distances and float64 samples disagree below that).
    eps2 = (1e-6 * scale[:, None]) ** 2
    false = (delta**2 > rtol**2 * (r2 + eps2)) | ((r2 + delta**2) > (atol * scale[:, None]) ** 2)
    frac: np.ndarray = false.mean(axis=1)
    return frac


def _cao_terms(
    x: np.ndarray, lag: int, d: int, pts: int | np.ndarray, nn: np.ndarray, dist: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Cao's E(d) and E*(d) for reference points ``pts``; ``dist`` max-norm distances in d dims."""
    delta = _new_delta(x, lag, d, pts, nn)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.maximum(dist, delta) / dist
    ok = dist > 0
    e = np.where(ok, a, 0.0).sum(axis=1) / np.maximum(ok.sum(axis=1), 1)
    estar: np.ndarray = delta.mean(axis=1)
    e = np.where(ok.any(axis=1), e, np.nan)
    return e, estar


def _sweep_dense(
    x: np.ndarray,
    lag: int,
    max_dim: int,
    theiler: int,
    norm: str,
    rtol: float,
    atol: float,
    stop_below: float | None,
    max_ref: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Incremental all-pairs sweep for a block of series sharing ``lag``.

    The d-dimensional distance is ``D_d[i, j] = D_{d-1}[i, j] + (x_{i+(d-1) tau} -
    x_{j+(d-1) tau})^2`` (max instead of + for the max norm): one new term per
    dimension, no recomputation.
    Distances are float32 (only the *choice* of the nearest neighbour depends on
    them; the test statistics use the float64 samples).  Pairs inside the Theiler
    window, and points that drop out as d grows, are +inf.

    ``max_ref`` caps the number of reference points (queries) per series:
    evenly spaced points are tested against all others, which keeps the cost
    linear rather than quadratic in the series length beyond ``max_ref``.
    """
    n, t = x.shape
    out_a = np.full((n, max_dim), np.nan)
    out_b = np.full((n, max_dim), np.nan)
    scale = x.std(axis=1)
    m0 = t - lag
    if m0 < 2:
        return out_a, out_b
    xf = x.astype(np.float32)
    if max_ref is not None and m0 > max_ref:
        # reference points spread over the points that survive to the largest d
        top = max(t - max_dim * lag, 2)
        ref = np.unique(np.linspace(0, top - 1, min(max_ref, top)).round().astype(np.int64))
    else:
        ref = np.arange(m0)
    idx = np.arange(m0)

    full = ref.size == m0
    if full:
        return _sweep_full(x, xf, lag, max_dim, theiler, norm, rtol, atol, stop_below, scale, out_a, out_b)

    def pair_terms(shift: int, rr: np.ndarray, m: int) -> np.ndarray:
        tv: np.ndarray = xf[:, rr + shift, None] - xf[:, None, shift : shift + m]
        if norm == "euclidean":
            np.square(tv, out=tv)
        else:
            np.abs(tv, out=tv)
        return tv

    alive = np.arange(n)
    dist = pair_terms(0, ref, m0).copy()
    dist[:, np.abs(ref[:, None] - idx[None, :]) <= theiler] = np.inf
    m_prev = m0
    for d in range(1, max_dim + 1):
        m = t - d * lag
        if m < 2 or alive.size == 0:
            break
        if d > 1:
            s0 = (d - 1) * lag
            rr = ref[ref < m_prev]
            inc = pair_terms(s0, rr, m)
            if norm == "euclidean":
                dist[:, : rr.size, :m] += inc
            else:
                np.maximum(dist[:, : rr.size, :m], inc, out=dist[:, : rr.size, :m])
        dist[:, :, m:m_prev] = np.inf  # points without a (d+1)-th coordinate
        m_prev = m
        q = ref[ref < m]
        rows = dist[:, : q.size, :m]  # columns >= m are +inf
        cand = rows if norm == "euclidean" else np.where(rows > 0, rows, np.inf)  # Cao skips duplicates
        nn = cand.argmin(axis=2)
        nd = np.take_along_axis(rows, nn[:, :, None], axis=2)[:, :, 0].astype(np.float64)
        if not np.isfinite(nd).all():
            break  # some point has no admissible neighbour: too short for d
        xa = x[alive]
        if norm == "euclidean":
            frac = _fnn_fraction(xa, lag, d, q, nn, nd, scale[alive], rtol, atol)
            out_a[alive, d - 1] = frac
            if stop_below is not None:
                keep = ~(frac < stop_below)
                if not keep.all():
                    alive, dist, xf = alive[keep], dist[keep], xf[keep]
        else:
            ed, estar = _cao_terms(xa, lag, d, q, nn, nd)
            out_a[alive, d - 1] = ed
            out_b[alive, d - 1] = estar
    return out_a, out_b


def _sweep_full(
    x: np.ndarray,
    xf: np.ndarray,
    lag: int,
    max_dim: int,
    theiler: int,
    norm: str,
    rtol: float,
    atol: float,
    stop_below: float | None,
    scale: np.ndarray,
    out_a: np.ndarray,
    out_b: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_sweep_dense` when every point is a reference, on flat shifted tables.

    The pair terms ``e[i, j]`` of all T samples are stored row-major with row
    length T, and so is the distance table ``D[i, j]`` (rows ``i < T - tau``).
    Going from d to d+1 adds ``e[i + s, j + s]``, ``s = d tau``: in flat
    indices ``p = i T + j`` that is ``e_flat[p + s (T + 1)]``, so every
    dimension is *one contiguous add* of the two flat tables instead of a
    strided add over short rows (which cost 4x more per element).  Columns
    ``j >= T - d tau`` receive terms from the wrong row, but they are +inf by
    then (set when those points drop out) and stay +inf.  Every distance is the
    same float32 sum, in the same order, as in the strided version, and the
    ``argmin`` over a full row is the ``argmin`` over its admissible columns
    (the rest are +inf), so the results are identical.
    """
    n, t = x.shape
    m0 = t - lag
    e = xf[:, :, None] - xf[:, None, :]
    e = np.square(e, out=e) if norm == "euclidean" else np.abs(e, out=e)
    i0 = np.arange(m0)[:, None]
    j0 = np.arange(t)[None, :]
    pen = np.where((np.abs(i0 - j0) <= theiler) | (j0 >= m0), np.float32(np.inf), np.float32(0))
    dist = e[:, :m0, :] + pen  # (n, m0, t)
    alive = np.arange(n)
    done = np.zeros(n, dtype=bool)  # stopped but not yet compacted away
    m_prev = m0
    for d in range(1, max_dim + 1):
        m = t - d * lag
        if m < 2 or alive.size == 0 or done.all():
            break
        if d > 1:
            off = (d - 1) * lag * (t + 1)
            span = m * t  # rows still queried: i < m
            df = dist.reshape(dist.shape[0], -1)
            ef = e.reshape(e.shape[0], -1)
            if norm == "euclidean":
                np.add(df[:, :span], ef[:, off : off + span], out=df[:, :span])
            else:
                np.maximum(df[:, :span], ef[:, off : off + span], out=df[:, :span])
        dist[:, :, m:m_prev] = np.inf  # points without a (d+1)-th coordinate
        m_prev = m
        rows = dist[:, :m, :]  # columns >= m are +inf
        cand = rows if norm == "euclidean" else np.where(rows > 0, rows, np.inf)
        nn = cand.argmin(axis=2)
        nd = np.take_along_axis(rows, nn[:, :, None], axis=2)[:, :, 0].astype(np.float64)
        # A series with a point that has no admissible neighbour is too short
        # for d (the same for every series of the batch under the Euclidean norm;
        # under Cao's, which skips duplicates, it depends on the series: stop only
        # those, so that results never depend on which series share a batch).
        done = done | ~np.isfinite(nd).all(axis=1)
        if done.all():
            break
        xa = x[alive]
        if norm == "euclidean":
            with np.errstate(invalid="ignore"):
                frac = _fnn_fraction(xa, lag, d, m, nn, nd, scale[alive], rtol, atol)
            out_a[alive[~done], d - 1] = frac[~done]
            if stop_below is not None:
                stop = (frac < stop_below) | done
                if 4 * stop.sum() >= stop.size:  # compact once a quarter has stopped
                    keep = ~stop
                    alive, dist, e = alive[keep], dist[keep], e[keep]
                    done = np.zeros(alive.size, dtype=bool)
                else:
                    done = stop  # still computed (cheaper than copying the tables), not stored
        else:
            with np.errstate(invalid="ignore"):
                ed, estar = _cao_terms(xa, lag, d, m, nn, nd)
            out_a[alive[~done], d - 1] = ed[~done]
            out_b[alive[~done], d - 1] = estar[~done]
    return out_a, out_b


#: The kd-tree sweep queries at most this many reference points (evenly spread over the
#: points that exist at every dimension); neighbours are still searched among all points.
#: Series up to this length are unchanged; a 10^6-sample series costs a tenth of the queries
#: (the FNN fraction of 10^5 points has a standard error under 0.002).
TREE_MAX_REF = 100_000


def _sweep_tree(
    x1: np.ndarray,
    lag: int,
    max_dim: int,
    theiler: int,
    norm: str,
    rtol: float,
    atol: float,
    stop_below: float | None,
    workers: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """kd-tree sweep for one long series."""
    from scipy.spatial import cKDTree  # imported here: 0.3 s of start-up for every other caller

    t = x1.size
    top = max(t - max_dim * lag, 2)
    ref_all = (
        np.unique(np.linspace(0, top - 1, TREE_MAX_REF).round().astype(np.int64)) if t - lag > TREE_MAX_REF else None
    )
    out_a = np.full(max_dim, np.nan)
    out_b = np.full(max_dim, np.nan)
    scale = np.array([x1.std()])
    p = np.inf if norm == "max" else 2
    for d in range(1, max_dim + 1):
        m = t - d * lag
        if m < 2 * theiler + 3:
            break
        pts = np.stack([x1[k * lag : k * lag + m] for k in range(d)], axis=1)
        tree = cKDTree(pts, balanced_tree=_TREE_BALANCED)
        ref = np.arange(m) if ref_all is None else ref_all[ref_all < m]
        nn_r = np.full(ref.size, -1)
        nd_r = np.zeros(ref.size)
        todo_r = np.arange(ref.size)  # positions in ref still without a neighbour
        k = min(m, _TREE_K0)
        while todo_r.size:
            todo = ref[todo_r]
            dd, ii = tree.query(pts[todo] if todo.size < m else pts, k=k, p=p, workers=workers)
            dd = np.atleast_2d(dd.reshape(todo.size, -1))
            ii = np.atleast_2d(ii.reshape(todo.size, -1))
            ok = np.abs(ii - todo[:, None]) > theiler
            if norm == "max":
                ok &= dd > 0
            got = ok.any(axis=1)
            first = ok.argmax(axis=1)
            g = np.flatnonzero(got)
            sel = todo_r[g]
            nn_r[sel] = ii[g, first[g]]
            nd_r[sel] = dd[g, first[g]]
            todo_r = todo_r[~got]
            if k >= m:
                break
            k = min(m, _TREE_GROWTH * k)
        valid = nn_r >= 0
        if not valid.all():
            nn_r = np.where(valid, nn_r, 0)
        dist = nd_r**2 if norm == "euclidean" else nd_r
        pts_arg = m if ref_all is None else ref
        if norm == "euclidean":
            frac = _fnn_fraction(x1[None, :], lag, d, pts_arg, nn_r[None, :], dist[None, :], scale, rtol, atol)
            out_a[d - 1] = frac[0]
            if stop_below is not None and frac[0] < stop_below:
                break
        else:
            e, estar = _cao_terms(x1[None, :], lag, d, pts_arg, nn_r[None, :], dist[None, :])
            out_a[d - 1] = e[0]
            out_b[d - 1] = estar[0]
    return out_a, out_b


def _run(
    x: ArrayLike,
    lags: ArrayLike,
    max_dim: int,
    theiler: ArrayLike | None,
    norm: str,
    rtol: float,
    atol: float,
    stop_below: float | None,
    dense_limit: int,
    max_ref: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    x, lags, max_dim, th = _check(x, lags, max_dim, theiler)
    n, t = x.shape
    out_a = np.full((n, max_dim), np.nan)
    out_b = np.full((n, max_dim), np.nan)
    if t > dense_limit:
        for s in range(n):
            out_a[s], out_b[s] = _sweep_tree(x[s], lags[s], max_dim, th[s], norm, rtol, atol, stop_below)
        return out_a, out_b
    for key in sorted(set(zip(lags.tolist(), th.tolist()))):
        members = np.flatnonzero((lags == key[0]) & (th == key[1]))
        full = max_ref is None or t - key[0] <= max_ref
        chunk = max(1, (_FULL_CHUNK_ELEMENTS if full else _CHUNK_ELEMENTS) // (t * t))
        for c in range(0, members.size, chunk):
            sel = members[c : c + chunk]
            a, b = _sweep_dense(x[sel], key[0], max_dim, key[1], norm, rtol, atol, stop_below, max_ref)
            out_a[sel], out_b[sel] = a, b
    return out_a, out_b


def false_nearest_neighbours(
    x: ArrayLike,
    lags: ArrayLike,
    max_dim: int = 10,
    *,
    rtol: float = 10.0,
    atol: float = 2.0,
    theiler: ArrayLike | None = None,
    stop_below: float | None = None,
    dense_limit: int = 1500,
    max_ref: int | None = None,
) -> np.ndarray:
    """Fraction of false nearest neighbours for d = 1..max_dim (Kennel et al.).

    A neighbour j of i in d dimensions (Euclidean distance R_d) is false when the
    (d+1)-th coordinate separates them: ``|x_{i+d tau} - x_{j+d tau}| > rtol R_d``
    (distance-ratio test) or ``sqrt(R_d^2 + delta^2) > atol sigma`` (attractor-size
    test, sigma the series' standard deviation).

    Parameters
    ----------
    x : np.ndarray [shape=(N, T)] or [shape=(T,)]
    lags : int or np.ndarray [shape=(N,)]
        Delay of each series.
    max_dim : int
        Largest dimension D tested.
    rtol, atol : float
        Kennel's tolerances (10 and 2, as nolitsa and DelayEmbeddings.jl).
    theiler : int or np.ndarray [shape=(N,)], optional
        Theiler window w; default the series' lag.  It keeps neighbours that
        are near only because they lie on the same stretch of trajectory (on
        a finely sampled flow they always pass Kennel's test) out of the test.
        Cost: nothing on the batched path; 1.2-1.6x the kd-tree time on
        10,000 Lorenz samples at lag 17.  On the long series measured
        (BENCHMARKS.md) it moved no chosen dimension; on 100-frame pixel
        series it changes about a fifth of them.  ``theiler=0`` disables it.
    stop_below : float, optional
        Stop a series once its fraction falls below this (later entries NaN);
        the results up to there are unchanged.
    dense_limit : int
        Series longer than this use a kd-tree, shorter ones the batched
        all-pairs sweep.
    max_ref : int, optional
        Batched sweep only: test at most this many evenly spaced reference
        points per series (each against all points).  None tests all.

    Returns
    -------
    np.ndarray [shape=(N, max_dim)]
        ``out[:, d-1]`` is the false fraction at dimension d; NaN where the
        series is too short for d (fewer than two points) or stopped.
    """
    frac, _ = _run(x, lags, max_dim, theiler, "euclidean", rtol, atol, stop_below, dense_limit, max_ref)
    return frac


def cao_curves(
    x: ArrayLike, lags: ArrayLike, max_dim: int = 10, *, theiler: ArrayLike | None = None, dense_limit: int = 1500
) -> tuple[np.ndarray, np.ndarray]:
    """Cao's E1(d) and E2(d) for d = 1..max_dim - 1 (max norm).

    Returns
    -------
    e1, e2 : np.ndarray [shape=(N, max_dim - 1)]
        ``E1(d) = E(d+1) / E(d)``; ``E2(d) = E*(d+1) / E*(d)``.  E1 saturates near
        1 at the embedding dimension; E2 stays near 1 for every d on noise.
    """
    e, estar = _run(x, lags, max_dim, theiler, "max", 0.0, 0.0, None, dense_limit)
    with np.errstate(divide="ignore", invalid="ignore"):
        e1 = e[:, 1:] / e[:, :-1]
        e2 = estar[:, 1:] / estar[:, :-1]
    return e1, e2


@dataclass(frozen=True)
class DimChoice:
    """Chosen dimensions and the rule that chose each (one of :data:`DIM_RULES`)."""

    dims: np.ndarray
    rules: np.ndarray


def _choose(
    curve: np.ndarray,
    accept: np.ndarray,
    best: Callable[..., np.ndarray],
    names: tuple[str, str],
    constant: ArrayLike | None,
) -> DimChoice:
    """First accepted d per series, else the best d by ``best``; too-short / constant rules."""
    n = curve.shape[0]
    dims = np.ones(n, dtype=np.int64)
    rules = np.full(n, names[0], dtype=object)
    hit = accept.any(axis=1)
    dims[hit] = accept[hit].argmax(axis=1) + 1
    miss = ~hit
    finite = np.isfinite(curve).any(axis=1)
    sel = miss & finite
    if sel.any():
        dims[sel] = best(curve[sel], axis=1) + 1
        rules[sel] = names[1]
    rules[miss & ~finite] = "too-short"
    if constant is not None:
        dims[np.asarray(constant)] = 1
        rules[np.asarray(constant)] = "constant"
    return DimChoice(dims=dims, rules=rules.astype(str))


def choose_dim_fnn(fnn: np.ndarray, *, threshold: float = 0.05, constant: ArrayLike | None = None) -> DimChoice:
    """First d whose false fraction is below ``threshold`` (``fnn-threshold``).

    When no d reaches it, the d of the smallest fraction (``fnn-minimum``); a
    series with no computable d gets 1 (``too-short``); constant series 1.
    """
    fnn = np.atleast_2d(fnn)
    return _choose(fnn, fnn < threshold, np.nanargmin, ("fnn-threshold", "fnn-minimum"), constant)


def choose_dim_cao(e1: np.ndarray, *, threshold: float = 0.1, constant: ArrayLike | None = None) -> DimChoice:
    """First d with ``E1(d) >= 1 - threshold`` (``cao-saturation``).

    Otherwise the d of the largest E1 (``cao-maximum``); constant series 1.
    """
    e1 = np.atleast_2d(e1)
    return _choose(e1, e1 >= 1.0 - threshold, np.nanargmax, ("cao-saturation", "cao-maximum"), constant)
