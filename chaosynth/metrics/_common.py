"""Input checks and chunked numpy helpers shared by the metric modules.

Videos are uint8, integer or float arrays [shape=(T, H, W)] or [shape=(T, H, W, C)]
on the 0-255 scale; a 3-D array is one channel.  Large clips are processed in
chunks of frames converted to float64 one at a time, so a 250-frame 352x288 RGB
clip never needs a full float64 copy.
"""

from __future__ import annotations

import math

import numpy as np

from chaosynth.errors import ParameterError

_CHUNK_ELEMS = 4_000_000  # float64 elements per chunk (32 MB)
LUMA = (0.299, 0.587, 0.114)  # ITU-R BT.601 luma weights of R, G, B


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
    """Ratio ``num / den`` with 0/0 = 1 and x/0 = inf."""
    if den == 0:
        return 1.0 if num == 0 else math.inf
    return num / den


def _windows(n: int, window: int) -> list[tuple[int, int]]:
    return [(s, s + window) for s in range(0, n - window + 1, window)]


def _luma(v: np.ndarray) -> np.ndarray:
    """Float64 grey frames [shape=(T, H, W)]: the channel itself, or BT.601 luma of RGB."""
    c = v.shape[3]
    if c == 1:
        return np.asarray(v[..., 0], dtype=np.float64)
    if c not in (3, 4):
        raise ParameterError(f"expected 1 (grey), 3 (RGB) or 4 (RGBA) channels, got {c}")
    out = np.empty(v.shape[:3])
    step = _chunk(v)
    for i in range(0, v.shape[0], step):
        x = np.asarray(v[i : i + step, ..., :3], dtype=np.float64)
        out[i : i + x.shape[0]] = x @ np.asarray(LUMA)
    return out
