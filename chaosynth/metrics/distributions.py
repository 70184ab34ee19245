"""Distribution distances between clips: temporal power spectra, intensity histograms, source self-reference."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.metrics._common import _CHUNK_ELEMS, _array, _chunk, _video
from chaosynth.pixels import to_uint8
from chaosynth.validation import positive_int

__all__ = ["histogram_distance", "self_reference", "spectrum_distance"]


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


def spectrum_distance(a: ArrayLike, b: ArrayLike, *, nperseg: int = 32, max_pixels: int = 16384) -> float:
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
            chunk = to_uint8(chunk)
        flat = np.ascontiguousarray(chunk).reshape(-1, 1, c)  # one tall image per chunk
        for ch in range(c):
            hist[ch] += cv2.calcHist([flat], [ch], None, [256], [0, 256]).ravel()
    return hist


def histogram_distance(a: ArrayLike, b: ArrayLike) -> float:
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


def self_reference(source: ArrayLike, fn: Callable[..., float], **kwargs: Any) -> float:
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
