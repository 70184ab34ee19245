"""Pixel agreement of a forecast with a known truth: MSE, PSNR, SSIM, horizon errors, valid time.

For stochastic content the MSE-optimal long-range forecast is the mean frame,
so these say nothing past a few frames.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.metrics._common import _array, _chunk, _f64, _mean_and_var_maps, _ratio, _video
from chaosynth.validation import positive_float, positive_int

__all__ = ["horizon_errors", "mse", "per_frame_errors", "psnr", "ssim", "valid_prediction_time"]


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


def mse(a: ArrayLike, b: ArrayLike) -> float:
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


def psnr(a: ArrayLike, b: ArrayLike, *, data_range: float = 255.0) -> float:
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


def ssim(a: ArrayLike, b: ArrayLike) -> float:
    """Mean SSIM over frames (scikit-image, ``data_range=255``, channels for colour).

    Parameters
    ----------
    a, b : np.ndarray [shape=(T, H, W[, C])]
        Same shape; H, W >= 7.
    """
    x, y = _pair(a, b, ("a", "b"))
    return float(_per_frame_ssim(x, y).mean())


def _truth_sigma(truth: np.ndarray) -> float:
    """Square root of the mean per-component temporal variance: RMSE of the mean-frame forecast."""
    _, var = _mean_and_var_maps(truth)
    return float(np.sqrt(var.mean()))


def horizon_errors(
    truth: ArrayLike, pred: ArrayLike, horizons: Sequence[int | str] = (1, 5, 10, 25, "all"), *, with_ssim: bool = True
) -> dict:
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


def per_frame_errors(truth: ArrayLike, pred: ArrayLike, *, with_ssim: bool = True) -> dict:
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


def valid_prediction_time(truth: ArrayLike, pred: ArrayLike, threshold: float = 0.5) -> int:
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
