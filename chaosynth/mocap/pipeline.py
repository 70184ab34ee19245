"""Extend a motion-capture recording by chaotic phase-space modelling (paper section 3.1).

:func:`synthesize_motion` is the whole mocap pipeline, pure (arrays in, arrays
out; no files):

1. :class:`~chaosynth.mocap.motion.MotionEncoding` turns the AMC channels into a
   stationary series: root ground velocity in the heading frame, yaw rate,
   unwrapped angles; near-constant channels are carried.
2. One kernel model (or a baseline) is fitted on the series: by default a
   time-aligned multivariate delay embedding of all channels together
   (``univariate=True`` embeds each channel on its own, the paper's comparison).
   Columns that drift over the clip (the root height on a tilted floor, a
   slow head turn) are levelled first (:func:`level_series`); the embedding
   span is kept short and the no-stall rule set so that the iterated model
   loops through every whole stride of the clip (:func:`fit_series`).
3. The model is iterated from frame ``start``; over a long continuation
   each channel's spread is brought back within 0.85-1.15 of the recording's
   and the loop seams are blended (:mod:`chaosynth.mocap.cleanup`); the
   continuation is decoded (velocities integrated back from frame
   ``start``, angles wrapped), clamped to the ASF limits widened to the
   recording's range (``limits="observed"``, the default), and the root is
   moved so the supporting foot does not slide (``plant_feet``).
   ``limits="asf"`` clamps every frame, the recording too, and shifts the
   root so that clamping does not drag a planted foot (:func:`keep_contacts`).

The output is the input's frames ``0..start`` (unchanged, except with
``limits="asf"``) followed by the continuation.

:func:`synthesize_positions` does the same for generic 3-D joint positions
(``(T, J, 3)``): joints relative to a reference joint, plus that joint's
per-frame displacement, integrated back.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from chaosynth import presets
from chaosynth.errors import ParameterError
from chaosynth.mocap.amc import Motion
from chaosynth.mocap.asf import Skeleton
from chaosynth.mocap.motion import MotionEncoding, clamp_to_limits
from chaosynth.mocap.rotations import wrap_degrees
from chaosynth.params import PredictParams
from chaosynth.predict import no_stall
from chaosynth.predict.no_stall import loop_window  # noqa: F401 (re-exported)
from chaosynth.validation import positive_float, positive_int

__all__ = [
    "MOCAP_PARAMS", "MOCAP_MODEL_OPTIONS", "MOCAP_DETREND", "POSITIONS_PARAMS", "MIN_FRAMES", "DEFAULT_LIMITS",
    "synthesize_motion",
    "synthesize_positions", "fit_motion_model", "keep_contacts", "level_series", "observed_limits", "clamp_to",
]  # fmt: skip

#: The defaults live in :mod:`chaosynth.presets` (BENCHMARKS.md, "Motion capture", has the
#: measurements): the kernel settings for CMU walks (:data:`~chaosynth.presets.MOCAP_MODEL`, degrees
#: kept as they are), the extra kernel arguments (a short span and the ``loop`` rule, see
#: :func:`fit_series`) and the levelling threshold (see :func:`level_series`).
MOCAP_PARAMS: PredictParams = presets.MOCAP_PARAMS
MOCAP_MODEL_OPTIONS = presets.MOCAP_MODEL_OPTIONS
MOCAP_DETREND = presets.MOCAP_DETREND

#: Settings for generic joint positions (same model).
POSITIONS_PARAMS = MOCAP_PARAMS

#: Gain of :func:`~chaosynth.mocap.cleanup.plant_feet` on the continuation (0: off).
PLANT_GAIN = 0.3

#: Fewest input frames accepted (the embedding needs a few cycles' worth of rows).
MIN_FRAMES = presets.MOCAP_MIN_FRAMES


def _check_frames(n_input: int, n_total, start, what: str = "values") -> tuple[int, int]:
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


def _model_stats(model, names: list[str]) -> dict:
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


LIMITS = ("observed", "asf", "none")

#: Default joint-limit mode: the recording verbatim, the continuation within the range it reached.
DEFAULT_LIMITS = "observed"


def observed_limits(skeleton: Skeleton, values) -> np.ndarray:
    """ASF limits widened to the range ``values`` reach (angles wrapped as :func:`clamp_to_limits` does).

    Returns
    -------
    np.ndarray [shape=(C, 2)]
    """
    v = np.asarray(values, dtype=np.float64)
    lim = skeleton.channel_limits().copy()
    finite = np.all(np.isfinite(lim), axis=1)
    ang = skeleton.angle_channels() & finite
    w = v.copy()
    centre = lim[ang].mean(axis=1)
    w[:, ang] = wrap_degrees(w[:, ang], centre)
    lim[finite, 0] = np.minimum(lim[finite, 0], w[:, finite].min(axis=0))
    lim[finite, 1] = np.maximum(lim[finite, 1], w[:, finite].max(axis=0))
    return lim


def clamp_to(skeleton: Skeleton, values, limits: np.ndarray) -> np.ndarray:
    """:func:`clamp_to_limits` with given ``limits [shape=(C, 2)]`` (angles wrapped about the ASF middles)."""
    v = np.asarray(values, dtype=np.float64).copy()
    asf = skeleton.channel_limits()
    finite = np.all(np.isfinite(asf), axis=1)
    ang = skeleton.angle_channels() & finite
    v[:, ang] = wrap_degrees(v[:, ang], asf[ang].mean(axis=1))
    return np.clip(v, limits[:, 0], limits[:, 1])


def keep_contacts(skeleton: Skeleton, raw: np.ndarray, clamped: np.ndarray, *, softness: float = 0.01,
                  leak: float = 0.6, fps: float = presets.MOCAP_FPS, feet=None) -> tuple[np.ndarray, float]:
    """Move the root so that clamping joint limits does not drag the supporting foot.

    Clamping a hip or an ankle to its ASF limits while that leg is on the
    ground moves the planted foot (the CMU walks exceed their hip limits at
    push-off by up to 9 degrees, which triples their foot skating).  Let
    ``d_f(t)`` be the displacement clamping gives foot ``f`` (unclamped minus
    clamped position).  The root shift follows the *changes* of the
    supporting foot's displacement, and relaxes back to zero::

        s(t) = a s(t-1) + sum_f w_f(t) (d_f(t) - d_f(t-1)),   a = exp(-1 / (leak fps))

    with ``w_f`` proportional to ``exp(-(h_f - h_min) / softness)`` of the
    feet's heights in the unclamped pose.  A planted foot so keeps its place
    while it bears the weight, a change of supporting foot moves nothing
    abruptly, and the relaxation (``leak`` seconds) keeps the walking speed.

    Parameters
    ----------
    skeleton : Skeleton
    raw, clamped : np.ndarray [shape=(T, C)]
        The same frames before and after :func:`clamp_to_limits`.
    softness : float
        Metres; how sharply the lower foot takes the weight.
    leak : float
        Seconds; time constant of the return of the shift to zero.
    fps : float
    feet : sequence of str, optional
        Joints whose position is kept; default the balls of the feet of
        :func:`~chaosynth.mocap.gait.find_feet` (skeletons without two feet
        are returned unchanged).

    Returns
    -------
    values : np.ndarray [shape=(T, C)]
        ``clamped`` with ``TX TY TZ`` corrected.
    max_shift : float
        Largest root shift, metres.
    """
    from chaosynth.mocap.gait import find_feet, foot_heights
    from chaosynth.mocap.skeleton import forward_kinematics, joint_names

    names = joint_names(skeleton)
    try:
        groups, balls = find_feet(skeleton)
    except ParameterError:
        return clamped, 0.0
    feet = balls if feet is None else tuple(feet)
    if len(raw) < 2 or not all(f in names for f in feet):
        return clamped, 0.0
    p_raw = forward_kinematics(skeleton, raw)
    p_cl = forward_kinematics(skeleton, clamped)
    h = foot_heights(p_raw, names, groups)  # (T, 2)
    w = np.exp(-(h - h.min(axis=1, keepdims=True)) / softness)
    w /= w.sum(axis=1, keepdims=True)
    idx = [names.index(f) for f in feet]
    disp = p_raw[:, idx] - p_cl[:, idx]  # (T, F, 3) metres, world
    inc = np.einsum("tf,tfk->tk", w[1:], np.diff(disp, axis=0))
    a = float(np.exp(-1.0 / (leak * fps)))
    shift = np.zeros((len(raw), 3))
    shift[0] = w[0] @ disp[0]
    for t in range(1, len(raw)):
        shift[t] = a * shift[t - 1] + inc[t - 1]
    out = clamped.copy()
    col = {ch: i for i, ch in enumerate(skeleton.root_order)}
    for k, ch in enumerate(("TX", "TY", "TZ")):
        out[:, col[ch]] += shift[:, k] / skeleton.units.metres_per_unit
    return out, float(np.linalg.norm(shift, axis=1).max())


def level_series(series: np.ndarray, names: list[str], anchor: int, detrend) -> tuple[np.ndarray, list[str]]:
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


def build_model(params: PredictParams, model_options: dict | None = None, *, fps: float = presets.MOCAP_FPS):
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


def fit_series(series: np.ndarray, params: PredictParams, model_options: dict | None = None, *, fps: float = presets.MOCAP_FPS):
    """Fit the model of ``params`` and ``model_options`` on ``series``.

    ``loop=True`` (the default, :data:`MOCAP_MODEL_OPTIONS`) is the kernel's
    loop rule (:mod:`chaosynth.predict.no_stall`): the no-stall window is
    set from the series' dominant period and the number of training rows so
    that the model cycles through every whole stride, its memory to the
    embedding span plus one.
    """
    return build_model(params, model_options, fps=fps).fit(series)


def fit_motion_model(skeleton: Skeleton, values, *, params: PredictParams = MOCAP_PARAMS, detrend=None,
                     anchor: int | None = None, model_options: dict | None = None, fps: float = presets.MOCAP_FPS):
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
        raise ParameterError(f"values: no channel moves over the {len(values)} frames (every channel is constant); "
                             "there is no motion to continue")  # fmt: skip
    series = enc.encode(values)
    anchor = len(series) - 1 if anchor is None else anchor
    series, levelled = level_series(series, enc.series_names, anchor, detrend)
    model = fit_series(series, params, model_options, fps=fps)
    return enc, series, model, levelled


def decode_continuation(enc: MotionEncoding, series_at_start: np.ndarray, future: np.ndarray,
                        frame_at_start: np.ndarray, *, clamp: bool = True) -> np.ndarray:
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


def forecast_series(model, series: np.ndarray, start: int, steps: int, *, blend: bool = True,
                    fps: float = presets.MOCAP_FPS, spread: bool = False) -> tuple[np.ndarray, int]:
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


def synthesize_motion(
    motion: Motion | np.ndarray,
    n_total: int,
    *,
    skeleton: Skeleton | None = None,
    params: PredictParams = MOCAP_PARAMS,
    start: int | None = None,
    limits: str = DEFAULT_LIMITS,
    contacts: bool = True,
    blend: bool = True,
    spread: bool = True,
    detrend=MOCAP_DETREND,
    model_options: dict | None = None,
    fps: float | None = None,
    on_stage: Callable[[str], None] | None = None,
) -> tuple[np.ndarray, dict]:
    """Continue a motion to ``n_total`` frames.

    Parameters
    ----------
    motion : Motion or np.ndarray [shape=(T, C)]
        A :class:`Motion`, or AMC values (then ``skeleton`` is required).
    n_total : int
        Frames of the output, input prefix included.
    skeleton : Skeleton, optional
        Required with raw values; must match ``motion.skeleton`` otherwise.
    params : PredictParams
        The model (default :data:`MOCAP_PARAMS`).
    start : int, optional
        Last input frame kept; the continuation predicts frame ``start + 1`` on.
        Default: the last input frame.  The model is trained on all input frames.
    limits : {"observed", "asf", "none"}
        Joint limits.  The model always learns from the input as recorded.
        ``"observed"`` (default, :data:`DEFAULT_LIMITS`): frames
        ``0..start`` are the input's values untouched, and the continuation
        is clamped to the ASF limits widened to the range the input reaches
        (:func:`observed_limits`).  ``"asf"``: the whole output *including
        the recording* is clamped to the ASF limits, so every frame is a
        legal pose (CMU trials exceed their own limits at the wrists,
        thumbs, neck and, at push-off, the hips; see ``contacts``): the
        copied frames then differ from the input.  ``"none"``: nothing is
        clamped.
    contacts : bool
        Shift the root of the continuation so the supporting foot does not
        slide (:func:`~chaosynth.mocap.cleanup.plant_feet`, gain
        :data:`PLANT_GAIN`); with ``limits="asf"`` instead so that clamping
        does not drag it (:func:`keep_contacts`).
    blend : bool
        Blend the model's loop seams (:func:`~chaosynth.mocap.cleanup.blend_seams`).
    spread : bool
        Rescale channels whose spread over a continuation of at least one
        clip length leaves :data:`~chaosynth.mocap.cleanup.SPREAD_BAND`
        (:func:`~chaosynth.mocap.cleanup.match_spread`).
    model_options : dict, optional
        Extra kernel arguments (e.g. ``max_span_fraction``), and ``loop`` (see
        :func:`fit_series`).  Default :data:`MOCAP_MODEL_OPTIONS`.
    fps : float, optional
        Frame rate (default ``motion.fps``, or 120 with raw values).
    on_stage : callable, optional
        Called with a short label before each stage (progress reporting).

    Returns
    -------
    values : np.ndarray [shape=(n_total, C)]
        Rows ``0..start`` are the input's, unchanged (with ``limits="asf"``
        clamped, root shifted to keep the feet); the rest is synthesised.
    stats : dict
        Frames, channels embedded and carried, lag/dim summary, timings.
    """
    if isinstance(motion, Motion):
        if skeleton is not None and skeleton is not motion.skeleton and skeleton != motion.skeleton:
            raise ParameterError("skeleton: differs from motion.skeleton")
        skeleton = motion.skeleton
        values = motion.values
        fps = motion.fps if fps is None else fps
    else:
        if skeleton is None:
            raise ParameterError("skeleton: required when motion is an array of values")
        values = np.asarray(motion, dtype=np.float64)
    if values.ndim != 2 or values.shape[1] != skeleton.n_channels:
        raise ParameterError(f"values: expected shape (T, {skeleton.n_channels}), got {values.shape}")
    if not np.all(np.isfinite(values)):
        raise ParameterError("values: contains NaN or infinite values")
    n_total, start = _check_frames(len(values), n_total, start)
    fps = positive_float(presets.MOCAP_FPS if fps is None else fps, "fps")
    if limits not in LIMITS:
        raise ParameterError(f"limits: expected one of {LIMITS}, got {limits!r}")
    stage = on_stage or (lambda _label: None)
    timings = {}

    t0 = time.perf_counter()
    stage("embedding")
    enc, series, model, levelled = fit_motion_model(skeleton, values, params=params, detrend=detrend, anchor=start,
                                                    model_options=model_options, fps=fps)
    timings["fit"] = time.perf_counter() - t0

    t1 = time.perf_counter()
    stage("predicting")
    steps = n_total - start - 1
    future, n_blended = forecast_series(model, series, start, steps, blend=blend, fps=fps, spread=spread)
    timings["forecast"] = time.perf_counter() - t1

    t2 = time.perf_counter()
    stage("decoding")
    cont = decode_continuation(enc, series[start], future, values[start], clamp=False)
    out = np.vstack([values[: start + 1], cont])
    n_clamped, shift = 0, 0.0
    if limits == "asf":
        raw = out
        out = clamp_to_limits(skeleton, raw)
        diff = out - raw
        ang = skeleton.angle_channels()
        diff[:, ang] = wrap_degrees(diff[:, ang])
        n_clamped = int(np.count_nonzero(np.abs(diff[: start + 1]) > 1e-9))
        if contacts:
            out, shift = keep_contacts(skeleton, raw, out, fps=fps)
    elif limits == "observed":
        out[start + 1 :] = clamp_to(skeleton, out[start + 1 :], observed_limits(skeleton, values))
    plant_shift = 0.0
    if contacts and PLANT_GAIN > 0 and limits != "asf":  # with asf limits keep_contacts has moved the root
        from chaosynth.mocap.cleanup import plant_feet

        out, plant_shift = plant_feet(skeleton, out, start, fps=fps, gain=PLANT_GAIN)
        if blend:  # planting can step the root velocity: blend again, on the series of the output
            from chaosynth.mocap.cleanup import SEAM_SECONDS, blend_seams

            enc_out = enc.encode(out)
            smooth, n2 = blend_seams(enc_out, start, enc.encode(values),
                                     width=max(1, int(round(SEAM_SECONDS * fps))))  # fmt: skip
            if n2:
                n_blended += n2
                out[start + 1 :] = enc.decode(smooth[start:], out[start], wrap="limits")[1:]
                if limits == "observed":
                    out[start + 1 :] = clamp_to(skeleton, out[start + 1 :], observed_limits(skeleton, values))
    timings["decode"] = time.perf_counter() - t2

    stats = {
        "frames_in": int(len(values)),
        "frames_out": int(n_total),
        "start": int(start),
        "frames_synthesised": int(steps),
        "channels": int(values.shape[1]),
        "series_channels": int(enc.n_series),
        "channels_carried": enc.carried_names,
        "univariate": bool(params.univariate),
        "limits": limits,
        "input_values_clamped": n_clamped,
        "contact_shift_max_m": round(shift, 4),
        "planting_shift_max_m": round(plant_shift, 4),
        "seam_steps_blended": int(n_blended),
        "levelled": levelled,
    }
    stats.update(_model_stats(model, enc.series_names))
    stats["seconds"] = {k: round(v, 4) for k, v in timings.items()}
    return out, stats


# ------------------------------------------------------------------ positions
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


def decode_positions(series: np.ndarray, reference: int, reference_start) -> np.ndarray:
    """Inverse of :func:`encode_positions`; the reference starts at ``reference_start`` (row 0)."""
    s = np.asarray(series, dtype=np.float64)
    rel = s.reshape(len(s), -1, 3).copy()
    vel = rel[:, reference].copy()
    vel[0] = 0.0
    ref = np.asarray(reference_start, float)[None, :] + np.cumsum(vel, axis=0)
    rel[:, reference] = 0.0
    return rel + ref[:, None, :]


def synthesize_positions(
    positions,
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
    n_total, start = _check_frames(len(p), n_total, start, "positions")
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
    stats = {
        "frames_in": int(len(p)),
        "frames_out": int(n_total),
        "start": int(start),
        "frames_synthesised": int(steps),
        "joints": int(j),
        "reference_joint": reference,
        "series_channels": int(series.shape[1]),
        "univariate": bool(params.univariate),
    }
    stats.update(_model_stats(model, names))
    stats["seconds"] = {"fit": round(t1 - t0, 4), "forecast": round(t2 - t1, 4),
                        "decode": round(time.perf_counter() - t2, 4)}  # fmt: skip
    return out, stats
