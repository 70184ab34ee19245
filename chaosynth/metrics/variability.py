"""Temporal variability of a long synthesis against its source: sigma, windowed std, drift, saturation."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.metrics._common import _chunk, _frame_means, _mean_temporal_std, _ratio, _video, _windows
from chaosynth.validation import positive_int

__all__ = ["saturation_excess", "temporal_sigma", "windowed_mean_drift", "windowed_std_ratio"]


def temporal_sigma(video: ArrayLike) -> float:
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


def _saturated_fraction(v: np.ndarray) -> float:
    step = _chunk(v)
    count = 0
    for i in range(0, v.shape[0], step):
        c = v[i : i + step]
        count += int(np.count_nonzero((c <= 0.5) | (c >= 254.5)))
    return count / v.size


def saturation_excess(source: ArrayLike, output: ArrayLike) -> float:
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


def windowed_std_ratio(source: ArrayLike, synth: ArrayLike, window: int) -> np.ndarray:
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


def windowed_mean_drift(source: ArrayLike, synth: ArrayLike, window: int) -> np.ndarray:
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
