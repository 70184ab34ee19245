"""The model of a motion: the kernel (or a baseline) fitted on the encoded series, iterated, decoded.

* :func:`fit_motion_model` encodes AMC values (:class:`~chaosynth.mocap.motion.MotionEncoding`),
  levels the columns that drift (:func:`level_series`) and fits the model
  (:func:`fit_series`: the settings of :data:`MOCAP_PARAMS` and the extra kernel
  arguments :data:`MOCAP_MODEL_OPTIONS`, a short span and the kernel's loop rule).
* :func:`forecast_series` iterates it from a row and blends its loop seams;
  :func:`decode_continuation` turns the predicted rows back into AMC values.
* :func:`model_stats` is the embedding summary the pipelines report, from the
  predictor's :meth:`~chaosynth.predict.base.Predictor.summary`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from chaosynth import presets
from chaosynth.errors import ParameterError
from chaosynth.mocap.motion import MotionEncoding, clamp_to_limits
from chaosynth.mocap.skeleton import Skeleton
from chaosynth.params import PredictParams
from chaosynth.predict import no_stall
from chaosynth.predict.base import Predictor
from chaosynth.predict.no_stall import loop_window
from chaosynth.validation import positive_int

__all__ = [
    "MOCAP_PARAMS", "MOCAP_MODEL_OPTIONS", "MOCAP_DETREND", "MIN_FRAMES", "LOOP_SECONDS",
    "check_frames", "model_stats", "level_series", "dominant_period", "loop_periods", "loop_window",
    "build_model", "fit_series", "fit_motion_model", "decode_continuation", "forecast_series",
]  # fmt: skip

#: The defaults live in :mod:`chaosynth.presets` (BENCHMARKS.md, "Motion capture", has the
#: measurements): the kernel settings for CMU walks (:data:`~chaosynth.presets.MOCAP_MODEL`, degrees
#: kept as they are), the extra kernel arguments (a short span and the ``loop`` rule, see
#: :func:`fit_series`) and the levelling threshold (see :func:`level_series`).
MOCAP_PARAMS: PredictParams = presets.MOCAP_PARAMS
MOCAP_MODEL_OPTIONS = presets.MOCAP_MODEL_OPTIONS
MOCAP_DETREND = presets.MOCAP_DETREND

#: Fewest input frames accepted (the embedding needs a few cycles' worth of rows).
MIN_FRAMES = presets.MOCAP_MIN_FRAMES


def check_frames(n_input: int, n_total: int, start: int | None, what: str = "values") -> tuple[int, int]:
    """Validate ``n_total`` and ``start`` for an input of ``n_input`` frames; returns them resolved."""
    if n_input < MIN_FRAMES:
        raise ParameterError(f"{what}: {n_input} frame(s); at least {MIN_FRAMES} are needed to model the motion")
    n_total = positive_int(n_total, "n_total")
    if start is None:
        start = n_input - 1
    else:
        start = int(start)
        if not 0 <= start < n_input:
            raise ParameterError(f"start: must be a frame in 0..{n_input - 1}, got {start}")
    if n_total <= start:
        raise ParameterError(
            f"n_total: {n_total} frames do not extend past frame start={start}; give at least {start + 2}"
        )
    return n_total, start


def model_stats(model: Predictor, names: list[str]) -> dict:
    """Embedding summary of a fitted predictor (kernel or baseline), from its :meth:`summary`."""
    summ = model.summary()
    stats: dict = {"method": summ.method}
    est = summ.estimate
    if est is None:
        return stats
    active = ~est.constant if summ.active is None else summ.active
    lags, dims = est.lags[active], est.dims[active]
    layout = summ.layout
    if layout is not None:
        lags, dims = np.asarray(layout.lags), np.asarray(layout.dims)
    stats["channels_embedded"] = int(active.sum())
    if active.any():
        el, ed = est.lags[active], est.dims[active]
        stats["lag_estimated"] = {"min": int(el.min()), "median": float(np.median(el)), "max": int(el.max())}
        stats["dim_estimated"] = {"min": int(ed.min()), "median": float(np.median(ed)), "max": int(ed.max())}
    if len(lags):
        stats["lag"] = {"min": int(lags.min()), "median": float(np.median(lags)), "max": int(lags.max())}
        stats["dim"] = {"min": int(dims.min()), "median": float(np.median(dims)), "max": int(dims.max())}
    if layout is not None:
        stats["embedding_width"] = int(layout.width)
        stats["embedding_span"] = int(layout.span)
        stats["attractor_rows"] = summ.attractor_rows
        stats["neighbours"] = summ.neighbours
        stats["bandwidth"] = summ.bandwidth
        cap = summ.cap
        if cap is not None and cap.n_capped:
            stats["span_capped_channels"] = int(cap.n_capped)
        if summ.no_stall:
            stats["no_stall_window"] = summ.stall_window
            stats["no_stall_memory"] = summ.stall_memory
        if summ.loop_period is not None:
            stats["loop_period_frames"] = round(float(summ.loop_period), 2)
    stats["per_channel"] = [
        {"name": n, "lag": int(lg), "dim": int(d)} for n, lg, d, a in zip(names, est.lags, est.dims, active) if a
    ]
    return stats


def level_series(
    series: np.ndarray, names: list[str], anchor: int, detrend: float | Sequence[str] | None
) -> tuple[np.ndarray, list[str]]:
    """Remove linear drifts from some columns, keeping their value at frame ``anchor``.

    Parameters
    ----------
    series : np.ndarray [shape=(T, K)]
    names : list of str
    anchor : int
    detrend : None, float, or sequence of str
        None: nothing.  A sequence: those columns.  A float ``r``: every column
        whose least-squares trend spans more than ``r`` standard deviations over
        the clip (``|slope| T / std > r``).

    Returns
    -------
    series : np.ndarray
        A copy with ``slope * (t - anchor)`` subtracted from the chosen columns.
    levelled : list of str
    """
    if detrend is None:
        return series, []
    t = np.arange(len(series), dtype=np.float64)
    tc = t - t.mean()
    slope = (tc @ (series - series.mean(axis=0))) / max(float(tc @ tc), 1e-300)
    if isinstance(detrend, (int, float)):
        sd = series.std(axis=0)
        pick = np.abs(slope) * len(series) > float(detrend) * np.where(sd > 0, sd, np.inf)
    else:
        want = set(detrend)
        pick = np.array([n in want for n in names], dtype=bool)
    out = series.copy()
    out[:, pick] -= slope[pick] * (t[:, None] - anchor)
    return out, [n for n, p in zip(names, pick) if p]


#: Range of the loop rule's period search, seconds: 0.3 to 3 s holds a walk's stride.
LOOP_SECONDS = (0.3, 3.0)


def dominant_period(series: np.ndarray, fps: float) -> float:
    """Period (frames) of the highest autocorrelation peak between 0.3 and 3 s, averaged over channels; nan if none."""
    return no_stall.dominant_period(series, loop_periods(fps))


def loop_periods(fps: float) -> tuple[float, float]:
    """The kernel's ``loop_periods`` (frames) for a recording at ``fps``: :data:`LOOP_SECONDS`."""
    return LOOP_SECONDS[0] * fps, LOOP_SECONDS[1] * fps


def _options(model_options: dict | None) -> dict:
    return dict(MOCAP_MODEL_OPTIONS if model_options is None else model_options)


def build_model(
    params: PredictParams, model_options: dict | None = None, *, fps: float = presets.MOCAP_FPS
) -> Predictor:
    """A fresh predictor; ``model_options`` (extra kernel arguments) apply to the kernel method only.

    With ``loop`` among them the kernel's loop rule searches the period
    between 0.3 and 3 s at ``fps`` (:func:`loop_periods`) unless
    ``loop_periods`` is given too.
    """
    opts = _options(model_options)
    if params.method == "kernel" and opts:
        if opts.get("loop"):
            opts.setdefault("loop_periods", loop_periods(fps))
        return params.build(**opts)
    return params.build()


def fit_series(
    series: np.ndarray, params: PredictParams, model_options: dict | None = None, *, fps: float = presets.MOCAP_FPS
) -> Predictor:
    """Fit the model of ``params`` and ``model_options`` on ``series``.

    ``loop=True`` (the default, :data:`MOCAP_MODEL_OPTIONS`) is the kernel's
    loop rule (:mod:`chaosynth.predict.no_stall`): the no-stall window is
    set from the series' dominant period and the number of training rows so
    that the model cycles through every whole stride, its memory to the
    embedding span plus one.
    """
    return build_model(params, model_options, fps=fps).fit(series)


def fit_motion_model(
    skeleton: Skeleton,
    values: ArrayLike,
    *,
    params: PredictParams = MOCAP_PARAMS,
    detrend: float | Sequence[str] | None = None,
    anchor: int | None = None,
    model_options: dict | None = None,
    fps: float = presets.MOCAP_FPS,
) -> tuple[MotionEncoding, np.ndarray, Predictor, list[str]]:
    """Encode ``values [shape=(T, C)]`` (levelling drifts, see :func:`level_series`) and fit the model.

    Returns
    -------
    encoding : MotionEncoding
    series : np.ndarray [shape=(T, K)]
        As modelled (levelled).
    model : Predictor
    levelled : list of str
    """
    enc = MotionEncoding.fit(skeleton, values)
    if enc.n_series == 0:
        raise ParameterError(f"values: no channel moves over the {np.shape(values)[0]} frames (every channel is constant); "
                             "there is no motion to continue")  # fmt: skip
    series = enc.encode(values)
    anchor = len(series) - 1 if anchor is None else anchor
    series, levelled = level_series(series, enc.series_names, anchor, detrend)
    model = fit_series(series, params, model_options, fps=fps)
    return enc, series, model, levelled


def decode_continuation(
    enc: MotionEncoding,
    series_at_start: np.ndarray,
    future: np.ndarray,
    frame_at_start: np.ndarray,
    *,
    clamp: bool = True,
) -> np.ndarray:
    """AMC values of the frames that follow ``frame_at_start`` given their series rows.

    Parameters
    ----------
    enc : MotionEncoding
    series_at_start : np.ndarray [shape=(K,)]
        Encoded row of the frame the continuation starts from.
    future : np.ndarray [shape=(S, K)]
    frame_at_start : np.ndarray [shape=(C,)]
    clamp : bool
        Clip to the ASF limits.

    Returns
    -------
    np.ndarray [shape=(S, C)]
    """
    rows = np.vstack([np.asarray(series_at_start, float)[None, :], future])
    out = enc.decode(rows, frame_at_start, wrap="limits")[1:]
    if clamp:
        out = clamp_to_limits(enc.skeleton, out)
    return out


def forecast_series(
    model: Predictor,
    series: np.ndarray,
    start: int,
    steps: int,
    *,
    blend: bool = True,
    fps: float = presets.MOCAP_FPS,
    spread: bool = False,
) -> tuple[np.ndarray, int]:
    """Iterate ``model`` from row ``start`` of ``series`` for ``steps`` rows; blend its loop seams.

    With ``spread`` the channels' spread over the continuation is first
    brought back within :data:`~chaosynth.mocap.cleanup.SPREAD_BAND` of the
    series' (:func:`~chaosynth.mocap.cleanup.match_spread`; for long
    syntheses, at least one clip length).

    Returns
    -------
    future : np.ndarray [shape=(steps, K)]
    n_blended : int
        Steps blended by :func:`~chaosynth.mocap.cleanup.blend_seams` (0 with ``blend=False``).
    """
    from chaosynth.mocap.cleanup import SEAM_SECONDS, blend_seams, match_spread

    future = model.forecast(steps, start=start)
    full = np.vstack([series[: start + 1], future])
    if spread:
        full, _ = match_spread(full, start, series, min_frames=len(series))
        future = full[start + 1 :]
    if not blend:
        return future, 0
    full, n = blend_seams(full, start, series, width=max(1, int(round(SEAM_SECONDS * fps))))
    return full[start + 1 :], n
