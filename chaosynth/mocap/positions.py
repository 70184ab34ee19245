"""Extend generic 3-D joint positions (``(T, J, 3)``) by the mocap model (:func:`synthesize_positions`).

Joints are taken relative to a reference joint (:func:`encode_positions`), plus
that joint's per-frame displacement, which is integrated back
(:func:`decode_positions`), so the output is absolute.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike

from chaosynth import presets
from chaosynth.errors import ParameterError
from chaosynth.mocap.model import MOCAP_PARAMS, check_frames, fit_series, model_stats
from chaosynth.params import PredictParams
from chaosynth.validation import positive_float

__all__ = ["POSITIONS_PARAMS", "encode_positions", "decode_positions", "synthesize_positions"]

#: Settings for generic joint positions (same model).
POSITIONS_PARAMS = MOCAP_PARAMS


def encode_positions(positions: np.ndarray, reference: int) -> np.ndarray:
    """Series of joint positions: every joint minus the reference, then the reference's displacement.

    Parameters
    ----------
    positions : np.ndarray [shape=(T, J, 3)]
    reference : int

    Returns
    -------
    np.ndarray [shape=(T, 3 J)]
        Columns ``3 j .. 3 j + 2`` hold joint ``j`` relative to the reference
        (zero, hence carried, for the reference itself) except for the
        reference's own columns, which hold its displacement from the previous
        frame (row 0 repeats row 1).
    """
    p = np.asarray(positions, dtype=np.float64)
    rel = p - p[:, reference : reference + 1]
    vel = np.zeros((len(p), 3))
    if len(p) > 1:
        vel[1:] = np.diff(p[:, reference], axis=0)
        vel[0] = vel[1]
    rel[:, reference] = vel
    return rel.reshape(len(p), -1)


def decode_positions(series: np.ndarray, reference: int, reference_start: ArrayLike) -> np.ndarray:
    """Inverse of :func:`encode_positions`; the reference starts at ``reference_start`` (row 0)."""
    s = np.asarray(series, dtype=np.float64)
    rel = s.reshape(len(s), -1, 3).copy()
    vel = rel[:, reference].copy()
    vel[0] = 0.0
    ref = np.asarray(reference_start, float)[None, :] + np.cumsum(vel, axis=0)
    rel[:, reference] = 0.0
    return rel + ref[:, None, :]


def synthesize_positions(
    positions: ArrayLike,
    n_total: int,
    *,
    reference: int = 0,
    params: PredictParams = POSITIONS_PARAMS,
    start: int | None = None,
    model_options: dict | None = None,
    fps: float = presets.MOCAP_FPS,
    on_stage: Callable[[str], None] | None = None,
) -> tuple[np.ndarray, dict]:
    """Continue 3-D joint trajectories to ``n_total`` frames.

    Joints are taken relative to joint ``reference`` (as in the paper's
    FutureLight experiment); the reference joint's own path is modelled as a
    per-frame displacement and integrated back, so the output is absolute.

    Parameters
    ----------
    positions : np.ndarray [shape=(T, J, 3)]
    n_total : int
    reference : int
        Index of the reference joint.
    params : PredictParams
    start : int, optional
    on_stage : callable, optional

    Returns
    -------
    positions : np.ndarray [shape=(n_total, J, 3)]
    stats : dict

    Examples
    --------
    Two joints circling, one a metre above the other, continued from 240 to 300
    frames:

    >>> import numpy as np
    >>> from chaosynth.mocap.positions import synthesize_positions
    >>> t = np.arange(240) / 120.0
    >>> path = np.stack([np.cos(2 * np.pi * t), np.sin(2 * np.pi * t), 0 * t], axis=1)
    >>> joints = np.stack([path, path + [0.0, 0.0, 1.0]], axis=1)
    >>> new, stats = synthesize_positions(joints, 300)
    >>> new.shape
    (300, 2, 3)
    >>> bool(np.allclose(new[:240], joints))
    True
    """
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 3 or p.shape[2] != 3 or p.shape[1] < 1:
        raise ParameterError(f"positions: expected shape (T, J, 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ParameterError("positions: contains NaN or infinite values")
    j = p.shape[1]
    reference = int(reference)
    if not 0 <= reference < j:
        raise ParameterError(f"reference: must be a joint index in 0..{j - 1}, got {reference}")
    n_total, start = check_frames(len(p), n_total, start, "positions")
    fps = positive_float(fps, "fps")
    stage = on_stage or (lambda _label: None)
    t0 = time.perf_counter()
    stage("embedding")
    series = encode_positions(p, reference)
    model = fit_series(series, params, model_options, fps=fps)
    t1 = time.perf_counter()
    stage("predicting")
    steps = n_total - start - 1
    future = model.forecast(steps, start=start)
    t2 = time.perf_counter()
    stage("decoding")
    cont = decode_positions(np.vstack([series[start : start + 1], future]), reference, p[start, reference])[1:]
    out = np.concatenate([p[: start + 1], cont], axis=0)
    names = [f"j{i}.{a}" for i in range(j) for a in "xyz"]
    stats: dict = {
        "frames_in": int(len(p)),
        "frames_out": int(n_total),
        "start": int(start),
        "frames_synthesised": int(steps),
        "joints": int(j),
        "reference_joint": reference,
        "series_channels": int(series.shape[1]),
        "univariate": bool(params.univariate),
    }
    stats.update(model_stats(model, names))
    stats["seconds"] = {"fit": round(t1 - t0, 4), "forecast": round(t2 - t1, 4),
                        "decode": round(time.perf_counter() - t2, 4)}  # fmt: skip
    return out, stats
