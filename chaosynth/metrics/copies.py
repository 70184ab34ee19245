"""Nearest source frame of every synthesized frame, and which ones are near-copies."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.metrics._common import _CHUNK_ELEMS, _chunk, _f64, _same_frame_shape, _video
from chaosynth.validation import positive_float, positive_int

__all__ = ["near_copies"]


def _sq_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared Euclidean distances between frames of a (Ta) and b (Tb), float64.

    Centred on a's mean frame per block of pixels (the matrix-product formula
    loses precision on uncentred 0-255 data).
    """
    A = a.reshape(a.shape[0], -1)
    B = b.reshape(b.shape[0], -1)
    n = A.shape[1]
    block = max(1, _CHUNK_ELEMS // max(1, A.shape[0] + B.shape[0]))
    d = np.zeros((B.shape[0], A.shape[0]))
    for j in range(0, n, block):
        x = np.asarray(A[:, j : j + block], dtype=np.float64)
        y = np.asarray(B[:, j : j + block], dtype=np.float64)
        m = x.mean(axis=0)
        x = x - m
        y = y - m
        d += np.einsum("ij,ij->i", y, y)[:, None] + np.einsum("ij,ij->i", x, x)[None, :] - 2.0 * (y @ x.T)
    np.maximum(d, 0.0, out=d)
    return d


def _frame_mse(a: np.ndarray, b: np.ndarray) -> float:
    d = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    return float(np.mean(d * d))


def _coarse(v: np.ndarray, max_dims: int) -> tuple[np.ndarray, int]:
    """Frames block-averaged by f x f to at most ``max_dims`` values; returns (frames, f)."""
    t, h, w, c = v.shape
    f = max(1, math.ceil(math.sqrt(h * w * c / max_dims)))
    if f == 1 or h < f or w < f:
        return v, 1
    hh, ww = (h // f) * f, (w // f) * f
    out = np.empty((t, hh // f, ww // f, c))
    if c in (1, 3, 4):  # OpenCV's area resize is the f x f block mean, and fast
        import cv2

        for i in range(t):
            frame = np.asarray(v[i, :hh, :ww], dtype=np.float32)
            small = cv2.resize(frame, (ww // f, hh // f), interpolation=cv2.INTER_AREA)
            out[i] = small.reshape(out.shape[1:])
        return out, f
    step = _chunk(v)
    for i in range(0, t, step):
        x = _f64(v, i, i + step)[:, :hh, :ww]
        out[i : i + x.shape[0]] = x.reshape(x.shape[0], hh // f, f, ww // f, f, c).mean(axis=(2, 4))
    return out, f


def _nearest_exact(bound: np.ndarray, queries: np.ndarray, refs: np.ndarray):
    """Exact nearest reference (MSE) of each query, pruned by lower bounds.

    ``bound[t, j]`` must not exceed the exact MSE between query t and reference j
    (block averaging gives such a bound).  References are tried in increasing
    bound order until the bound reaches the best exact MSE found.
    """
    order = np.argsort(bound, axis=1, kind="stable")
    slack = bound * (1 - 1e-4) - 1e-4  # float32 block means, matrix-product rounding
    best_j = np.empty(bound.shape[0], dtype=np.int64)
    best_d = np.empty(bound.shape[0])
    for t in range(bound.shape[0]):
        best, bj = math.inf, -1
        for j in order[t]:
            if not slack[t, j] < best:
                break
            e = _frame_mse(queries[t], refs[j])
            if e < best:
                best, bj = e, int(j)
        best_j[t], best_d[t] = bj, best
    return best_j, best_d


def near_copies(
    source: ArrayLike,
    synth: ArrayLike,
    threshold: float | None = None,
    *,
    fraction_of_median: float = 0.25,
    max_dims: int = 12288,
) -> dict:
    """Which synthesized frames are (near) copies of source frames.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
        At least 2 frames.
    synth : np.ndarray [shape=(T2, H, W[, C])]
    threshold : float or None
        MSE at or below which a frame is a near-copy.  Default:
        ``fraction_of_median`` (0.25) times the median, over source frames, of the
        MSE to their nearest *other* source frame, i.e. a synthesized frame
        counts as a copy when it is four times closer to some source frame than
        source frames typically are to each other.  A threshold of 0 (e.g. a
        source with repeated frames) still flags exact copies.
    fraction_of_median : float
        Factor of the default threshold.
    max_dims : int
        Speed-up: distances are first computed on frames block-averaged down to
        at most this many values (frames up to 64x64x3 are used as they are);
        these are lower bounds of the full-resolution MSE, so trying source
        frames in bound order and stopping when the bound passes the best exact
        MSE still finds the exact nearest frame.

    Returns
    -------
    dict
        ``nearest`` [shape=(T2,)] index of the nearest source frame (MSE),
        ``mse`` [shape=(T2,)] its exact MSE, ``is_copy`` bool [shape=(T2,)],
        ``threshold``, ``fraction`` of near-copies, and ``longest_run``: longest
        run of consecutive synthesized frames that are near-copies of
        consecutive source frames (a verbatim replay of k source frames gives k).
    """
    s = _video(source, "source", min_frames=2)
    y = _video(synth, "synth", min_frames=1)
    _same_frame_shape(s, y, "source", "synth")
    md = positive_int(max_dims, "max_dims")
    cs, f = _coarse(s, md)
    cy, _ = _coarse(y, md)
    n_values = float(np.prod(s.shape[1:]))
    # f*f times the coarse squared distance is at most the full squared distance
    nearest, dist = _nearest_exact(_sq_distances(cs, cy) * (f * f / n_values), y, s)
    if threshold is None:
        fac = positive_float(fraction_of_median, "fraction_of_median")
        dss = _sq_distances(cs, cs) * (f * f / n_values)
        np.fill_diagonal(dss, np.inf)
        _, nn_mse = _nearest_exact(dss, s, s)
        thr = fac * float(np.median(nn_mse))
    else:
        try:
            thr = float(threshold)
        except (TypeError, ValueError):
            raise ParameterError(f"threshold: expected a number, got {threshold!r}") from None
        if not math.isfinite(thr) or thr < 0:
            raise ParameterError(f"threshold: must be a finite number >= 0, got {threshold!r}")
    is_copy = dist <= thr
    longest = run = 0
    for t in range(len(dist)):
        if is_copy[t]:
            run = run + 1 if (t > 0 and is_copy[t - 1] and nearest[t] == nearest[t - 1] + 1) else 1
        else:
            run = 0
        longest = max(longest, run)
    return {
        "nearest": nearest,
        "mse": dist,
        "is_copy": is_copy,
        "threshold": thr,
        "fraction": float(is_copy.mean()),
        "longest_run": int(longest),
    }
