"""Every quality figure of chaosynth in one place (numpy, plus scikit-image for SSIM).

Videos are uint8, integer or float arrays [shape=(T, H, W)] or [shape=(T, H, W, C)]
on the 0-255 scale; a 3-D array is one channel.  Large clips are processed in
chunks of frames converted to float64 one at a time, so a 250-frame 352x288 RGB
clip never needs a full float64 copy.

Two families of figures:

* **Pixel agreement** against a known truth (short horizons only):
  :func:`mse`, :func:`psnr`, :func:`ssim`, :func:`horizon_errors`,
  :func:`valid_prediction_time`.  For stochastic content the MSE-optimal
  long-range forecast is the mean frame, so these say nothing past a few frames.
* **Statistics of long syntheses**, compared with the source:
  :func:`saturation_excess`, :func:`windowed_std_ratio`,
  :func:`windowed_mean_drift`, :func:`seam_ratio` / :func:`seam_ratio_change`,
  :func:`frame_jumps` / :func:`jump_excess`, :func:`near_copies`,
  :func:`spectrum_distance`, :func:`histogram_distance` (with
  :func:`self_reference` for the source-against-itself scale), gathered by
  :func:`texture_report`.

Acceptance bands used by callers (from the project's evaluation notes):
windowed std ratio within 0.7-1.3, mean drift <= 0.25 source sigma, seam ratio
change within +-0.15.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from chaosynth.jsonsafe import jsonable

from chaosynth.errors import ParameterError
from chaosynth.validation import positive_float, positive_int

__all__ = [
    "frame_jumps",
    "grid_borders",
    "histogram_distance",
    "horizon_errors",
    "jump_excess",
    "mse",
    "near_copies",
    "per_frame_errors",
    "psnr",
    "saturation_excess",
    "seam_ratio",
    "seam_ratio_change",
    "self_reference",
    "spectrum_distance",
    "ssim",
    "temporal_sigma",
    "texture_report",
    "valid_prediction_time",
    "windowed_mean_drift",
    "windowed_std_ratio",
]

_CHUNK_ELEMS = 4_000_000  # float64 elements per chunk (32 MB)


# --------------------------------------------------------------------------- helpers


def _array(x, name: str, *, min_frames: int = 1) -> np.ndarray:
    """Numeric array with a leading time axis; finite; not converted to float."""
    try:
        arr = np.asarray(x)
    except Exception:
        raise ParameterError(f"{name}: expected a numeric array, got {type(x).__name__}") from None
    if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise ParameterError(f"{name}: expected a numeric array, got dtype {arr.dtype}, shape {arr.shape}")
    if arr.ndim < 1:
        raise ParameterError(f"{name}: expected an array with a time axis, got shape {arr.shape}")
    if arr.shape[0] < min_frames:
        raise ParameterError(f"{name}: needs at least {min_frames} frames, got shape {arr.shape}")
    if np.issubdtype(arr.dtype, np.floating) and not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name}: contains NaN or infinite values, shape {arr.shape}")
    return arr


def _video(x, name: str, *, min_frames: int = 1) -> np.ndarray:
    """Validated video [shape=(T, H, W, C)] (a 3-D input gets C = 1)."""
    arr = _array(x, name, min_frames=min_frames)
    if arr.ndim == 3:
        arr = arr[..., None]
    if arr.ndim != 4:
        raise ParameterError(f"{name}: expected shape (T, H, W) or (T, H, W, C), got {arr.shape}")
    return arr


def _same_frame_shape(a: np.ndarray, b: np.ndarray, na: str, nb: str) -> None:
    if a.shape[1:] != b.shape[1:]:
        raise ParameterError(f"{nb}: frame shape {b.shape[1:]} differs from {na}'s {a.shape[1:]}")


def _chunk(arr: np.ndarray) -> int:
    per = max(1, int(np.prod(arr.shape[1:], dtype=np.int64)))
    return max(1, _CHUNK_ELEMS // per)


def _f64(arr: np.ndarray, start: int, stop: int) -> np.ndarray:
    return np.asarray(arr[start:stop], dtype=np.float64)


def _diffable(arr: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Frames [start, stop) in a type whose differences are exact: int16 for 8-bit data."""
    c = arr[start:stop]
    if c.dtype in (np.uint8, np.int8):
        return c.astype(np.int16)
    if np.issubdtype(c.dtype, np.integer):
        return c.astype(np.int64)
    return np.asarray(c, dtype=np.float64)


def _mean_and_var_maps(v: np.ndarray, start: int = 0, stop: int | None = None):
    """Per-element temporal mean and variance (ddof 0) over frames [start, stop).

    One pass of sums and sums of squares of the data shifted by the first frame:
    exact 0 for a constant pixel, and no cancellation problem on 0-255 values.
    """
    stop = v.shape[0] if stop is None else stop
    n = stop - start
    step = _chunk(v)
    ref = np.asarray(v[start], dtype=np.float64)
    total = np.zeros(v.shape[1:], dtype=np.float64)
    ss = np.zeros_like(total)
    for i in range(start, stop, step):
        d = _f64(v, i, min(i + step, stop)) - ref
        total += d.sum(axis=0)
        ss += np.einsum("t...,t...->...", d, d)
    mean = total / n
    var = np.maximum(ss / n - mean * mean, 0.0)
    return ref + mean, var


def _mean_temporal_std(v: np.ndarray, start: int = 0, stop: int | None = None) -> float:
    """Mean over pixels of the per-pixel temporal standard deviation."""
    _, var = _mean_and_var_maps(v, start, stop)
    return float(np.sqrt(var).mean())


def _frame_means(v: np.ndarray) -> np.ndarray:
    """Mean of each frame [shape=(T,)]."""
    step = _chunk(v)
    out = np.empty(v.shape[0])
    for i in range(0, v.shape[0], step):
        c = _f64(v, i, i + step)
        out[i : i + c.shape[0]] = c.reshape(c.shape[0], -1).mean(axis=1)
    return out


def _ratio(num: float, den: float) -> float:
    """num / den with 0/0 = 1 and x/0 = inf."""
    if den == 0:
        return 1.0 if num == 0 else math.inf
    return num / den


def _windows(n: int, window: int) -> list[tuple[int, int]]:
    return [(s, s + window) for s in range(0, n - window + 1, window)]


def temporal_sigma(video) -> float:
    """Mean over pixels of the per-pixel temporal standard deviation.

    Parameters
    ----------
    video : np.ndarray [shape=(T, H, W)] or [shape=(T, H, W, C)]

    Returns
    -------
    float
        The "source temporal sigma" used to normalise drifts.
    """
    v = _video(video, "video", min_frames=1)
    return _mean_temporal_std(v)


# --------------------------------------------------------------------------- long-synthesis statistics


def _saturated_fraction(v: np.ndarray) -> float:
    step = _chunk(v)
    count = 0
    for i in range(0, v.shape[0], step):
        c = v[i : i + step]
        count += int(np.count_nonzero((c <= 0.5) | (c >= 254.5)))
    return count / v.size


def saturation_excess(source, output) -> float:
    """Share of output values at 0 or 255 minus the source's own share.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
    output : np.ndarray [shape=(T2, H2, W2[, C])]
        Float values count as saturated when they round to 0 or 255
        (<= 0.5 or >= 254.5).

    Returns
    -------
    float
        In [-1, 1]; 0 means no more clipping than the source has.
    """
    s = _video(source, "source")
    o = _video(output, "output")
    return _saturated_fraction(o) - _saturated_fraction(s)


def windowed_std_ratio(source, synth, window: int) -> np.ndarray:
    """Temporal variability of each synthesized window relative to the source.

    For each non-overlapping window of ``window`` frames across ``synth``: the mean
    over pixels of the per-pixel temporal std, divided by the same figure for the
    source, averaged over the source's own non-overlapping windows of that length.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
    synth : np.ndarray [shape=(T2, H, W[, C])]
    window : int
        Window length in frames (>= 2, <= T and <= T2).  A trailing partial window
        is ignored.

    Returns
    -------
    np.ndarray [shape=(T2 // window,)]
        Ratios (1 = as lively as the source; callers check min/max in 0.7-1.3).
        A frozen window gives 0; against a frozen source 0/0 counts as 1.
    """
    window = positive_int(window, "window", minimum=2)
    s = _video(source, "source", min_frames=2)
    y = _video(synth, "synth", min_frames=2)
    src_w = _windows(s.shape[0], window)
    syn_w = _windows(y.shape[0], window)
    if not src_w:
        raise ParameterError(f"window: {window} is longer than the source ({s.shape[0]} frames)")
    if not syn_w:
        raise ParameterError(f"window: {window} is longer than the synthesis ({y.shape[0]} frames)")
    ref = float(np.mean([_mean_temporal_std(s, a, b) for a, b in src_w]))
    return np.array([_ratio(_mean_temporal_std(y, a, b), ref) for a, b in syn_w])


def windowed_mean_drift(source, synth, window: int) -> np.ndarray:
    """Drift of the mean intensity per window, in units of the source's temporal sigma.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
    synth : np.ndarray [shape=(T2, H, W[, C])]
    window : int
        Window length in frames (non-overlapping, trailing partial window ignored).

    Returns
    -------
    np.ndarray [shape=(T2 // window,)]
        ``|mean(window) - mean(source)| / sigma`` where sigma is the mean over
        pixels of the source's per-pixel temporal std (:func:`temporal_sigma`).
        Callers check max <= 0.25.  Against a frozen source: 0 if equal, else inf.
    """
    window = positive_int(window, "window", minimum=1)
    s = _video(source, "source", min_frames=2)
    y = _video(synth, "synth", min_frames=1)
    syn_w = _windows(y.shape[0], window)
    if not syn_w:
        raise ParameterError(f"window: {window} is longer than the synthesis ({y.shape[0]} frames)")
    mu = float(_frame_means(s).mean())
    sigma = _mean_temporal_std(s)
    ym = _frame_means(y)
    drifts = np.array([abs(float(ym[a:b].mean()) - mu) for a, b in syn_w])
    if sigma == 0:  # frozen source: any drift is infinitely many sigmas
        return np.where(drifts == 0, 0.0, np.inf)
    return drifts / sigma


def grid_borders(size: int, patch: int, stride: int | None = None, offset: int = 0) -> list[int]:
    """Border lines of a patch grid along one axis.

    Patch k covers ``[offset + k*stride, offset + k*stride + patch)``.  Its own
    region (the pixels it alone decides) ends where the next one's starts: for a
    tiling (``stride == patch``) at the next patch's first pixel; for overlapping
    patches in the middle of the overlap, ``start_{k+1} + (patch - stride) // 2``.
    The first patch's start and the last patch's end are borders too when they
    fall inside the image.  Other blending rules: pass explicit positions to
    :func:`seam_ratio`.

    Parameters
    ----------
    size : int
        Image size along the axis (W for columns, H for rows).
    patch : int
        Patch size.
    stride : int or None
        Step between patch starts (default ``patch``).
    offset : int
        Start of the first patch.

    Returns
    -------
    list of int
        Positions x in 1..size-1; x is the line between pixels x-1 and x.
    """
    size = positive_int(size, "size")
    patch = positive_int(patch, "patch")
    stride = patch if stride is None else positive_int(stride, "stride")
    try:
        offset = int(offset)
    except (TypeError, ValueError):
        raise ParameterError(f"offset: expected an integer, got {offset!r}") from None
    if offset < 0:
        raise ParameterError(f"offset: must be >= 0, got {offset}")
    starts = list(range(offset, size, stride))
    lines = set()
    if starts:
        lines.add(starts[0])
        lines.add(starts[-1] + patch)
    for nxt in starts[1:]:
        lines.add(nxt + (patch - stride) // 2)
    return sorted(x for x in lines if 0 < x < size)


def _border_list(values, name: str, size: int) -> np.ndarray:
    try:
        arr = np.unique(np.asarray(list(values), dtype=np.int64))
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected a list of integer positions, got {values!r}") from None
    if arr.size and (arr.min() < 1 or arr.max() > size - 1):
        raise ParameterError(f"{name}: positions must lie in 1..{size - 1} (line between pixels x-1 and x), got {arr.tolist()}")
    return arr


def _seam_sums(v: np.ndarray, xs: np.ndarray, ys: np.ndarray):
    """(border sum, border count, total sum, total count) of |spatial gradients|."""
    step = _chunk(v)
    bsum = tsum = 0.0
    bcnt = tcnt = 0
    for i in range(0, v.shape[0], step):
        c = _diffable(v, i, i + step)
        acc = np.float64 if c.dtype == np.float64 else np.int64
        gx = np.abs(np.diff(c, axis=2))  # (t, H, W-1, C): index j = line x = j + 1
        gy = np.abs(np.diff(c, axis=1))  # (t, H-1, W, C)
        tsum += float(gx.sum(dtype=acc)) + float(gy.sum(dtype=acc))
        tcnt += gx.size + gy.size
        if xs.size:
            sel = gx[:, :, xs - 1]
            bsum += float(sel.sum(dtype=acc))
            bcnt += sel.size
        if ys.size:
            sel = gy[:, ys - 1]
            bsum += float(sel.sum(dtype=acc))
            bcnt += sel.size
    return bsum, bcnt, tsum, tcnt


def seam_ratio(video, patch: int | None = None, stride: int | None = None, offset=0, *, xs=None, ys=None) -> float:
    """Mean |gradient| across patch-border lines over the mean |gradient| elsewhere.

    Parameters
    ----------
    video : np.ndarray [shape=(T, H, W[, C])]
    patch, stride, offset : int
        Patch grid (see :func:`grid_borders`); ``offset`` may be ``(oy, ox)``.
    xs, ys : sequence of int
        Explicit border lines instead of a grid: ``x`` is the line between pixel
        columns x-1 and x (across it the horizontal difference is taken), ``y``
        likewise for rows.  Either may be empty.

    Returns
    -------
    float
        ~1 when borders look like the rest of the frame; > 1 when the grid shows.
        Only the difference across each line counts (horizontal differences at
        the x lines, vertical at the y lines); "elsewhere" is every other
        horizontal and vertical neighbour difference.
    """
    v = _video(video, "video")
    _, h, w, _ = v.shape
    if xs is None and ys is None:
        if patch is None:
            raise ParameterError("seam_ratio: give either patch (and stride/offset) or xs/ys border positions")
        oy, ox = (offset, offset) if np.ndim(offset) == 0 else tuple(offset)
        xs = grid_borders(w, patch, stride, ox)
        ys = grid_borders(h, patch, stride, oy)
    xs = _border_list([] if xs is None else xs, "xs", w)
    ys = _border_list([] if ys is None else ys, "ys", h)
    if xs.size == 0 and ys.size == 0:
        raise ParameterError(f"seam_ratio: no border line inside the {w}x{h} frame")
    bsum, bcnt, tsum, tcnt = _seam_sums(v, xs, ys)
    if tcnt == bcnt:
        raise ParameterError("seam_ratio: every line is a border; nothing left to compare with")
    return _ratio(bsum / bcnt, (tsum - bsum) / (tcnt - bcnt))


def seam_ratio_change(source, output, xs=None, ys=None, *, patch=None, stride=None, offset=0) -> float:
    """``seam_ratio(output) / seam_ratio(source) - 1`` on the same border lines.

    Parameters
    ----------
    source, output : np.ndarray [shape=(T, H, W[, C])]
        Same H and W.
    xs, ys : sequence of int
        Border lines (see :func:`seam_ratio`), or give ``patch``/``stride``/``offset``.

    Returns
    -------
    float
        0 when the output's borders stand out no more than the same lines of the
        source; callers check it within +-0.15.
    """
    s = _video(source, "source")
    o = _video(output, "output")
    _same_frame_shape(s, o, "source", "output")
    kw = dict(patch=patch, stride=stride, offset=offset, xs=xs, ys=ys)
    return seam_ratio(o, **kw) / seam_ratio(s, **kw) - 1.0


def frame_jumps(video) -> np.ndarray:
    """Mean absolute difference between consecutive frames.

    Parameters
    ----------
    video : np.ndarray [shape=(T, H, W[, C])]

    Returns
    -------
    np.ndarray [shape=(T-1,)]
        ``jumps[t] = mean |video[t+1] - video[t]|``.
    """
    v = _video(video, "video", min_frames=2)
    step = max(2, _chunk(v))
    out = np.empty(v.shape[0] - 1)
    for i in range(0, v.shape[0] - 1, step - 1):
        c = _diffable(v, i, min(i + step, v.shape[0]))
        d = np.abs(np.diff(c, axis=0)).reshape(c.shape[0] - 1, -1)
        out[i : i + c.shape[0] - 1] = d.sum(axis=1, dtype=np.float64) / d.shape[1]
    return out


def jump_excess(source, output, *, percentile: float = 99.0) -> dict:
    """Output frame-to-frame jumps larger than the source's own large jumps.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
    output : np.ndarray [shape=(T2, H, W[, C])]
    percentile : float
        Threshold percentile of the source jumps (default 99).

    Returns
    -------
    dict
        ``threshold`` (the source's percentile jump), ``count`` (output jumps
        strictly above it), ``expected_count`` (what an output with the source's
        jump statistics would have: ``(1 - percentile/100)`` of its jumps),
        ``count_above_max`` (output jumps above the source's largest jump),
        ``max_ratio`` (largest output jump / threshold), ``indices`` (t such
        that the jump from frame t to t+1 is above the threshold).
        A clip looped n times has exactly n - 1 jumps above the threshold when
        the source's jumps are uniform; in general a verbatim replay also
        repeats the source's own top 1%, so ``count_above_max`` is the figure
        that isolates loop points.
    """
    p = float(percentile)
    if not 0 <= p <= 100:
        raise ParameterError(f"percentile: must be in 0..100, got {percentile!r}")
    sj = frame_jumps(_video(source, "source", min_frames=2))
    oj = frame_jumps(_video(output, "output", min_frames=2))
    thr = float(np.percentile(sj, p))
    above = np.flatnonzero(oj > thr)
    return {
        "threshold": thr,
        "count": int(above.size),
        "expected_count": (1.0 - p / 100.0) * oj.size,
        "count_above_max": int(np.count_nonzero(oj > sj.max())),
        "max_ratio": _ratio(float(oj.max()), thr),
        "indices": above.tolist(),
    }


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
    source, synth, threshold: float | None = None, *, fraction_of_median: float = 0.25, max_dims: int = 12288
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


# --------------------------------------------------------------------------- pixel agreement


def _pair(truth, pred, names=("truth", "pred")):
    a = _array(truth, names[0])
    b = _array(pred, names[1])
    if a.shape != b.shape:
        raise ParameterError(f"{names[1]}: shape {b.shape} differs from {names[0]}'s {a.shape}")
    return a, b


def _per_frame_mse(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    step = _chunk(a)
    out = np.empty(a.shape[0])
    for i in range(0, a.shape[0], step):
        d = _f64(a, i, i + step) - _f64(b, i, i + step)
        out[i : i + d.shape[0]] = (d * d).reshape(d.shape[0], -1).mean(axis=1)
    return out


def mse(a, b) -> float:
    """Mean squared error over all values.

    Parameters
    ----------
    a, b : np.ndarray [shape=(T, ...)]
        Same shape.
    """
    x, y = _pair(a, b, ("a", "b"))
    return float(_per_frame_mse(x, y).mean())


def _psnr_from_mse(m: float, data_range: float) -> float:
    return math.inf if m == 0 else 10.0 * math.log10(data_range**2 / m)


def psnr(a, b, *, data_range: float = 255.0) -> float:
    """Peak signal-to-noise ratio in dB, ``10 log10(data_range^2 / MSE)`` (inf if equal).

    Parameters
    ----------
    a, b : np.ndarray [shape=(T, ...)]
        Same shape, on the 0-255 scale by default.
    """
    rng = positive_float(data_range, "data_range")
    return _psnr_from_mse(mse(a, b), rng)


def _per_frame_ssim(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    from skimage.metrics import structural_similarity

    va = _video(a, "a")
    vb = _video(b, "b")
    if min(va.shape[1], va.shape[2]) < 7:
        raise ParameterError(f"ssim: frames must be at least 7x7 pixels, got shape {va.shape[1:]}")
    out = np.empty(va.shape[0])
    colour = va.shape[3] > 1
    for t in range(va.shape[0]):
        fa = np.asarray(va[t], dtype=np.float64)
        fb = np.asarray(vb[t], dtype=np.float64)
        if colour:
            out[t] = structural_similarity(fa, fb, data_range=255.0, channel_axis=-1)
        else:
            out[t] = structural_similarity(fa[..., 0], fb[..., 0], data_range=255.0)
    return out


def ssim(a, b) -> float:
    """Mean SSIM over frames (scikit-image, ``data_range=255``, channels for colour).

    Parameters
    ----------
    a, b : np.ndarray [shape=(T, H, W[, C])]
        Same shape; H, W >= 7.
    """
    x, y = _pair(a, b, ("a", "b"))
    return float(_per_frame_ssim(x, y).mean())


def _truth_sigma(truth: np.ndarray) -> float:
    """sqrt of the mean per-component temporal variance: RMSE of the mean-frame forecast."""
    _, var = _mean_and_var_maps(truth)
    return float(np.sqrt(var.mean()))


def horizon_errors(truth, pred, horizons: Sequence = (1, 5, 10, 25, "all"), *, with_ssim: bool = True) -> dict:
    """Errors of a forecast over its first h frames, for several h.

    Parameters
    ----------
    truth, pred : np.ndarray [shape=(T, H, W[, C])] (or any [shape=(T, ...)] without SSIM)
        Same shape; frame 0 is the first forecast step.
    horizons : sequence of int or 'all'
        Horizons in frames; those longer than T are left out.
    with_ssim : bool
        Also compute SSIM (needs video-shaped frames of at least 7x7).

    Returns
    -------
    dict
        ``{h: {"mse", "psnr", "nrmse"[, "ssim"]}}`` over frames ``0..h-1``
        (cumulative: MSE pooled, PSNR from the pooled MSE, SSIM the mean of the
        per-frame SSIM).  ``nrmse`` = RMSE / truth's temporal sigma (RMSE of the
        truth's own mean frame, so 1.0 = no better than predicting the mean).
    """
    a, b = _pair(truth, pred)
    per_mse = _per_frame_mse(a, b)
    per_ssim = _per_frame_ssim(a, b) if with_ssim else None
    sigma = _truth_sigma(a)
    out: dict = {}
    for h in horizons:
        if isinstance(h, str):
            if h != "all":
                raise ParameterError(f"horizons: entries must be positive integers or 'all', got {h!r}")
            n = a.shape[0]
        else:
            n = positive_int(h, "horizons")
            if n > a.shape[0]:
                continue
        m = float(per_mse[:n].mean())
        entry = {"mse": m, "psnr": _psnr_from_mse(m, 255.0), "nrmse": _ratio(math.sqrt(m), sigma)}
        if per_ssim is not None:
            entry["ssim"] = float(per_ssim[:n].mean())
        out[h] = entry
    return out


def per_frame_errors(truth, pred, *, with_ssim: bool = True) -> dict:
    """Error of every forecast frame on its own (the curves behind :func:`horizon_errors`).

    Parameters
    ----------
    truth, pred : np.ndarray [shape=(T, H, W[, C])] (or any [shape=(T, ...)] without SSIM)
        Same shape, 0-255 scale; frame 0 is the first forecast step.
    with_ssim : bool
        Also compute SSIM per frame (needs frames of at least 7x7).

    Returns
    -------
    dict of np.ndarray [shape=(T,)]
        ``mse``, ``psnr`` (inf where a frame is exact), ``nrmse`` (frame RMSE over
        the truth's temporal sigma, as :func:`valid_prediction_time` uses) and,
        with ``with_ssim``, ``ssim``.
    """
    a, b = _pair(truth, pred)
    per_mse = _per_frame_mse(a, b)
    sigma = _truth_sigma(a)
    out = {
        "mse": per_mse,
        "psnr": np.array([_psnr_from_mse(float(m), 255.0) for m in per_mse]),
        "nrmse": np.array([_ratio(math.sqrt(m), sigma) for m in per_mse]),
    }
    if with_ssim:
        out["ssim"] = _per_frame_ssim(a, b)
    return out


def valid_prediction_time(truth, pred, threshold: float = 0.5) -> int:
    """Number of leading frames predicted within a normalised error.

    Parameters
    ----------
    truth, pred : np.ndarray [shape=(T, ...)]
        Same shape.
    threshold : float
        Largest acceptable per-frame NRMSE: frame RMSE over the truth's temporal
        sigma (see :func:`horizon_errors`).

    Returns
    -------
    int
        The 0-based index of the first frame whose NRMSE exceeds ``threshold``,
        i.e. how many frames in a row stay valid; T if none exceeds it (a perfect
        prediction gives its length, a forecast wrong from frame 0 gives 0).
    """
    a, b = _pair(truth, pred)
    thr = positive_float(threshold, "threshold")
    sigma = _truth_sigma(a)
    nrmse = np.array([_ratio(math.sqrt(m), sigma) for m in _per_frame_mse(a, b)])
    bad = np.flatnonzero(nrmse > thr)
    return int(bad[0]) if bad.size else int(a.shape[0])


# --------------------------------------------------------------------------- distribution distances


def _pixel_subset(n: int, max_pixels: int) -> np.ndarray | slice:
    """At most ``max_pixels`` evenly spread element indices (deterministic)."""
    if n <= max_pixels:
        return slice(None)
    return np.unique(np.linspace(0, n - 1, max_pixels).round().astype(np.int64))


def _mean_psd(v: np.ndarray, nperseg: int, max_pixels: int) -> np.ndarray:
    """Mean over pixels of the Welch power spectrum over time, DC bin dropped.

    Welch's method by hand (scipy's per-call overhead dominated here): Hann
    window, half-overlapping segments, segment mean removed, periodograms
    averaged over segments and pixel series.  The absolute scale is irrelevant:
    spectra are normalised before comparison.
    """
    flat = v.reshape(v.shape[0], -1)
    flat = flat[:, _pixel_subset(flat.shape[1], max_pixels)]
    t, n_series = flat.shape
    hop = nperseg - nperseg // 2  # noverlap = nperseg // 2, as scipy
    n_seg = 1 + (t - nperseg) // hop
    win = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(nperseg) / nperseg)  # periodic Hann, as scipy
    total = np.zeros(nperseg // 2 + 1)
    block = max(1, _CHUNK_ELEMS // max(1, 2 * n_seg * nperseg))
    for j in range(0, n_series, block):
        x = np.ascontiguousarray(np.asarray(flat[:, j : j + block], dtype=np.float64).T)  # (P, T)
        seg = np.lib.stride_tricks.sliding_window_view(x, nperseg, axis=1)[:, ::hop][:, :n_seg]
        seg = (seg - seg.mean(axis=2, keepdims=True)) * win
        spec = np.fft.rfft(seg, axis=2)
        total += (spec.real**2 + spec.imag**2).sum(axis=(0, 1))
    total[1 : (nperseg + 1) // 2] *= 2  # one-sided: fold the negative frequencies (not DC/Nyquist)
    return total[1:] / (n_series * n_seg)


def _log_shape(psd: np.ndarray) -> np.ndarray:
    tot = psd.sum()
    norm = psd / tot if tot > 0 else np.zeros_like(psd)
    return np.log10(norm + 1e-10)


def spectrum_distance(a, b, *, nperseg: int = 32, max_pixels: int = 16384) -> float:
    """Distance between the mean temporal power spectra of two clips.

    Per-pixel Welch spectra over time (Hann window, ``nperseg`` frames, half
    overlap, mean removed per segment) are averaged over pixels, the DC bin is
    dropped, each spectrum is normalised to sum 1 (shape only: amplitude is
    :func:`windowed_std_ratio`'s job), and the result is the mean absolute
    difference of the log10 spectra, in decades.  The fixed segment length puts
    clips of different lengths on the same frequency grid.

    Parameters
    ----------
    a, b : np.ndarray [shape=(T, H, W[, C])]
        Frame sizes may differ.
    nperseg : int
        Segment length; reduced to the shorter clip's length if needed (>= 4).
    max_pixels : int
        Spectra of at most this many pixel series (channels count separately),
        evenly spread over the frame: the mean spectrum converges long before
        all 300,000 series of a 352x288 RGB clip are used.

    Returns
    -------
    float
        0 for identical clips.
    """
    x = _video(a, "a", min_frames=4)
    y = _video(b, "b", min_frames=4)
    n = min(positive_int(nperseg, "nperseg", minimum=4), x.shape[0], y.shape[0])
    mp = positive_int(max_pixels, "max_pixels")
    return float(np.mean(np.abs(_log_shape(_mean_psd(x, n, mp)) - _log_shape(_mean_psd(y, n, mp)))))


def _histograms(v: np.ndarray) -> np.ndarray:
    """Per-channel counts of the values rounded to 0..255 [shape=(C, 256)]."""
    import cv2

    c = v.shape[-1]
    hist = np.zeros((c, 256), dtype=np.float64)
    step = _chunk(v)
    for i in range(0, v.shape[0], step):
        chunk = v[i : i + step]
        if chunk.dtype != np.uint8:
            chunk = np.clip(np.rint(chunk), 0, 255).astype(np.uint8)
        flat = np.ascontiguousarray(chunk).reshape(-1, 1, c)  # one tall image per chunk
        for ch in range(c):
            hist[ch] += cv2.calcHist([flat], [ch], None, [256], [0, 256]).ravel()
    return hist


def histogram_distance(a, b) -> float:
    """Earth-mover distance between intensity histograms, in grey levels.

    Values are rounded and clipped to the integers 0..255; per channel the
    distance is the L1 distance between the cumulative histograms (the 1-D
    Wasserstein distance), averaged over channels.  Shifting a clip by +c
    without clipping gives exactly c.

    Parameters
    ----------
    a, b : np.ndarray [shape=(T, H, W[, C])]
        Same number of channels; lengths and sizes may differ.

    Returns
    -------
    float
        0 for identical value distributions.
    """
    x = _video(a, "a")
    y = _video(b, "b")
    if x.shape[-1] != y.shape[-1]:
        raise ParameterError(f"b: has {y.shape[-1]} channels, a has {x.shape[-1]}")
    hx = _histograms(x).astype(np.float64)
    hy = _histograms(y).astype(np.float64)
    cx = np.cumsum(hx / hx.sum(axis=1, keepdims=True), axis=1)
    cy = np.cumsum(hy / hy.sum(axis=1, keepdims=True), axis=1)
    return float(np.abs(cx - cy).sum(axis=1).mean())


def self_reference(source, fn: Callable, **kwargs) -> float:
    """``fn(first half, second half)`` of the source: the source-to-itself scale.

    Parameters
    ----------
    source : np.ndarray [shape=(T, ...)]
    fn : callable
        A distance such as :func:`spectrum_distance` or :func:`histogram_distance`.
    **kwargs
        Passed to ``fn``.

    Returns
    -------
    float
        Callers report ``distance(source, synth) / self_reference(source, fn)``:
        1.0 means the synthesis is as close to the source as the source's halves
        are to each other.
    """
    s = _array(source, "source", min_frames=2)
    if not callable(fn):
        raise ParameterError(f"fn: expected a callable distance, got {type(fn).__name__}")
    half = s.shape[0] // 2
    return float(fn(s[:half], s[half:], **kwargs))


# --------------------------------------------------------------------------- report


def _borders_arg(patch_borders):
    if patch_borders is None:
        return None
    if isinstance(patch_borders, dict):
        return dict(patch_borders)
    try:
        xs, ys = patch_borders
    except (TypeError, ValueError):
        raise ParameterError(
            f"patch_borders: expected (xs, ys), or a dict of seam_ratio arguments (xs/ys or patch/stride/offset), got {patch_borders!r}"
        ) from None
    return {"xs": xs, "ys": ys}


def texture_report(
    source,
    synth_full,
    *,
    n_source: int,
    patch_borders=None,
    window: int | None = None,
    near_copy_threshold: float | None = None,
) -> dict:
    """All long-synthesis figures for an output that starts with the source.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
        The input clip (at least 4 frames).
    synth_full : np.ndarray [shape=(T_full, H, W[, C])]
        The output: ``synth_full[:n_source]`` is (a copy of) the source and
        ``synth_full[n_source:]`` the synthesized continuation.
    n_source : int
        Where the synthesized part starts.
    patch_borders : (xs, ys) or dict or None
        Patch-grid border lines (see :func:`seam_ratio`); a dict may hold
        ``patch``/``stride``/``offset`` instead.  Without it no seam figures.
    window : int or None
        Window for the std ratio and mean drift; default
        ``max(2, min(50, T // 2, T_synth))``.
    near_copy_threshold : float or None
        See :func:`near_copies`.

    Returns
    -------
    dict
        JSON-ready (plain ints/floats/lists; non-finite values as None):
        ``n_source``, ``n_synth``, ``window``, ``saturation_excess``,
        ``std_ratios``, ``std_ratio_min``, ``std_ratio_max``, ``mean_drifts``,
        ``mean_drift_max``, ``jump_threshold``, ``jump_count``,
        ``jump_expected_count``, ``jump_count_above_max``, ``jump_max_ratio``
        (jumps over ``synth_full[n_source-1:]``, so the source-to-synthesis
        transition counts), ``near_copy_fraction``, ``near_copy_longest_run``,
        ``near_copy_threshold``, ``spectrum_distance``, ``spectrum_self``,
        ``spectrum_ratio``, ``histogram_distance``, ``histogram_self``,
        ``histogram_ratio`` (ratios: distance over the source-halves distance),
        and with ``patch_borders`` ``seam_ratio_source``, ``seam_ratio_synth``,
        ``seam_ratio_change``.
    """
    s = _video(source, "source", min_frames=4)
    full = _video(synth_full, "synth_full", min_frames=2)
    _same_frame_shape(s, full, "source", "synth_full")
    n0 = positive_int(n_source, "n_source")
    if n0 >= full.shape[0] - 1:
        raise ParameterError(
            f"n_source: {n0} leaves fewer than 2 synthesized frames in synth_full of shape {full.shape}"
        )
    y = full[n0:]
    ts, ty = s.shape[0], y.shape[0]
    if window is None:
        window = max(2, min(50, ts // 2, ty))
    window = positive_int(window, "window", minimum=2)

    ratios = windowed_std_ratio(s, y, window)
    drifts = windowed_mean_drift(s, y, window)
    jumps = jump_excess(s, full[n0 - 1 :])
    copies = near_copies(s, y, near_copy_threshold)
    nper = max(4, min(32, ts // 2, ty))
    spec = spectrum_distance(s, y, nperseg=nper)
    spec_self = self_reference(s, spectrum_distance, nperseg=nper)
    hist = histogram_distance(s, y)
    hist_self = self_reference(s, histogram_distance)
    report = {
        "n_source": ts,
        "n_synth": ty,
        "window": window,
        "saturation_excess": saturation_excess(s, y),
        "std_ratios": ratios,
        "std_ratio_min": float(ratios.min()),
        "std_ratio_max": float(ratios.max()),
        "mean_drifts": drifts,
        "mean_drift_max": float(drifts.max()),
        "jump_threshold": jumps["threshold"],
        "jump_count": jumps["count"],
        "jump_expected_count": jumps["expected_count"],
        "jump_count_above_max": jumps["count_above_max"],
        "jump_max_ratio": jumps["max_ratio"],
        "near_copy_fraction": copies["fraction"],
        "near_copy_longest_run": copies["longest_run"],
        "near_copy_threshold": copies["threshold"],
        "spectrum_distance": spec,
        "spectrum_self": spec_self,
        "spectrum_ratio": _ratio(spec, spec_self),
        "histogram_distance": hist,
        "histogram_self": hist_self,
        "histogram_ratio": _ratio(hist, hist_self),
    }
    borders = _borders_arg(patch_borders)
    if borders is not None:
        r_src = seam_ratio(s, **borders)
        r_syn = seam_ratio(y, **borders)
        report["seam_ratio_source"] = r_src
        report["seam_ratio_synth"] = r_syn
        report["seam_ratio_change"] = r_syn / r_src - 1.0
    return jsonable(report)
