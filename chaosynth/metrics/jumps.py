"""Frame-to-frame jumps of a synthesis against the source's own large jumps."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.metrics._common import _chunk, _diffable, _ratio, _video

__all__ = ["frame_jumps", "jump_excess"]


def frame_jumps(video: ArrayLike) -> np.ndarray:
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


def jump_excess(source: ArrayLike, output: ArrayLike, *, percentile: float = 99.0) -> dict:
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
