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

The pieces live in modules of one idea each, whose names this module re-exports:
:mod:`~chaosynth.mocap.model` (fitting, iterating and decoding the model),
:mod:`~chaosynth.mocap.limits` (joint limits), :mod:`~chaosynth.mocap.contacts`
(:func:`keep_contacts`) and :mod:`~chaosynth.mocap.positions` (joint positions).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Callable

import numpy as np

from chaosynth import presets
from chaosynth.errors import ParameterError
from chaosynth.mocap.contacts import keep_contacts
from chaosynth.mocap.formats.amc import Motion
from chaosynth.mocap.limits import DEFAULT_LIMITS, LIMITS, clamp_to, observed_limits
from chaosynth.mocap.model import (  # noqa: F401 (re-exported)
    LOOP_SECONDS,
    MIN_FRAMES,
    MOCAP_DETREND,
    MOCAP_MODEL_OPTIONS,
    MOCAP_PARAMS,
    build_model,
    check_frames,
    decode_continuation,
    dominant_period,
    fit_motion_model,
    fit_series,
    forecast_series,
    level_series,
    loop_periods,
    loop_window,
    model_stats,
)
from chaosynth.mocap.motion import clamp_to_limits
from chaosynth.mocap.positions import (  # noqa: F401 (re-exported)
    POSITIONS_PARAMS,
    decode_positions,
    encode_positions,
    synthesize_positions,
)
from chaosynth.mocap.rotations import wrap_degrees
from chaosynth.mocap.skeleton import Skeleton
from chaosynth.params import PredictParams
from chaosynth.validation import positive_float

__all__ = [
    "MOCAP_PARAMS", "MOCAP_MODEL_OPTIONS", "MOCAP_DETREND", "POSITIONS_PARAMS", "MIN_FRAMES", "DEFAULT_LIMITS",
    "synthesize_motion",
    "synthesize_positions", "fit_motion_model", "keep_contacts", "level_series", "observed_limits", "clamp_to",
]  # fmt: skip

# The former private names, for code that imported them from here.
_check_frames = check_frames
_model_stats = model_stats

#: Gain of :func:`~chaosynth.mocap.cleanup.plant_feet` on the continuation (0: off).
PLANT_GAIN = 0.3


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
    detrend: float | Sequence[str] | None = MOCAP_DETREND,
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

    Examples
    --------
    Continue the first 240 frames of a walk to 300 (from the repository root,
    which holds ``samples/``):

    >>> import numpy as np
    >>> from chaosynth.mocap.formats.amc import read_amc
    >>> from chaosynth.mocap.formats.asf import read_asf
    >>> from chaosynth.mocap.pipeline import synthesize_motion
    >>> skeleton = read_asf("samples/07.asf")
    >>> walk = read_amc("samples/07_01.amc", skeleton)
    >>> values, stats = synthesize_motion(walk.values[:240], 300, skeleton=skeleton)
    >>> values.shape
    (300, 62)
    >>> bool(np.array_equal(values[:240], walk.values[:240]))
    True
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
    n_total, start = check_frames(len(values), n_total, start)
    fps = positive_float(presets.MOCAP_FPS if fps is None else fps, "fps")
    if limits not in LIMITS:
        raise ParameterError(f"limits: expected one of {LIMITS}, got {limits!r}")
    stage = on_stage or (lambda _label: None)
    timings = {}

    t0 = time.perf_counter()
    stage("embedding")
    enc, series, model, levelled = fit_motion_model(
        skeleton, values, params=params, detrend=detrend, anchor=start, model_options=model_options, fps=fps
    )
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
    stats.update(model_stats(model, enc.series_names))
    stats["seconds"] = {k: round(v, 4) for k, v in timings.items()}
    return out, stats
