"""Figures of merit for synthesised motion: held-out accuracy and long-synthesis checks.

Pure numpy on AMC values (plus the gait helpers of :mod:`chaosynth.mocap.gait`).

Held-out accuracy (:func:`held_out_errors`)
    Train on the first frames of a trial (by default the split of ``chaosynth
    evaluate``, :func:`chaosynth.evaluation.protocol.split_point`), forecast the
    rest from the last training frame, and measure at fixed horizons (seconds):

    * **joint-angle error**: mean over the moving bone rotation channels
      (root excluded; channels the encoding carries excluded) of the absolute
      wrapped difference, degrees;
    * **joint-position error**: mean over the joints (root excluded) of the
      Euclidean distance between forward-kinematics positions taken relative
      to the root joint (root-relative, world orientation, so a heading error
      counts), centimetres; and the absolute root ground-plane error, cm.

Long synthesis (:func:`long_synthesis_report`)
    Compares a synthesised continuation with its source: joint limits, bone
    lengths, gait period (foot-height autocorrelation), per-channel standard
    deviation of the encoded series in windows of one source length, forward
    speed in the same windows, frame-to-frame jumps and foot skating.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import TypedDict

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.evaluation.protocol import DEFAULT_TRAIN_FRACTION, split_point
from chaosynth.mocap.asf import Skeleton
from chaosynth.mocap.gait import foot_heights, foot_skating, forward_speed
from chaosynth.mocap.model import decode_continuation, forecast_series
from chaosynth.mocap.motion import MotionEncoding, clamp_to_limits
from chaosynth.mocap.pipeline import MOCAP_DETREND, fit_motion_model, level_series
from chaosynth.mocap.rotations import wrap_degrees
from chaosynth.mocap.skeleton import bone_lengths, forward_kinematics, joint_names
from chaosynth.params import PredictParams
from chaosynth.periodicity import autocorrelation_period
from chaosynth.presets import MOCAP_FPS, MOCAP_MIN_FRAMES

__all__ = ["HORIZONS", "angle_channel_mask", "pose_errors", "held_out_errors", "limit_violation",
           "max_joint_jump", "long_synthesis_report", "LIMITS"]  # fmt: skip

#: Horizons of the held-out table, seconds.
HORIZONS = (0.25, 0.5, 1.0)


class QualityLimits(TypedDict):
    """The pass thresholds of :func:`long_synthesis_report` (the type of :data:`LIMITS`)."""

    gait_period_rel: float
    std_ratio: tuple[float, float]
    std_ratio_fail_fraction: float
    std_ratio_floor: float
    forward_speed_rel: float
    skating_ratio: float
    channel_jump_ratio: float


#: Pass thresholds of :func:`long_synthesis_report`.
LIMITS: QualityLimits = {
    "gait_period_rel": 0.02,
    "std_ratio": (0.8, 1.2),
    "std_ratio_fail_fraction": 0.02,
    "std_ratio_floor": 0.7,
    "forward_speed_rel": 0.03,
    "skating_ratio": 1.2,
    "channel_jump_ratio": 1.2,
}


def angle_channel_mask(skeleton: Skeleton, values: ArrayLike) -> np.ndarray:
    """Bone (non-root) rotation channels that move in ``values`` (std > 1e-6 after unwrapping)."""
    v = np.asarray(values, dtype=np.float64)
    ang = skeleton.angle_channels().copy()
    ang[: len(skeleton.root_order)] = False
    un = np.unwrap(v[:, ang], period=360.0, axis=0)
    moving = np.zeros_like(ang)
    moving[np.flatnonzero(ang)] = un.std(axis=0) > 1e-6
    return moving


def pose_errors(
    skeleton: Skeleton, truth: ArrayLike, pred: ArrayLike, *, channels: np.ndarray | None = None
) -> dict[str, np.ndarray]:
    """Per-frame errors between two motions of equal length.

    Parameters
    ----------
    skeleton : Skeleton
    truth, pred : np.ndarray [shape=(T, C)]
    channels : np.ndarray [shape=(C,), dtype=bool], optional
        Angle channels averaged for ``angle_deg`` (default :func:`angle_channel_mask` of ``truth``).

    Returns
    -------
    dict of np.ndarray [shape=(T,)]
        ``angle_deg`` (mean absolute wrapped difference), ``position_cm``
        (mean root-relative joint distance, root excluded), ``root_cm``
        (ground-plane distance of the root joint).
    """
    truth = np.asarray(truth, dtype=np.float64)
    pred = np.asarray(pred, dtype=np.float64)
    if truth.shape != pred.shape:
        raise ParameterError(f"pred: shape {pred.shape} differs from truth {truth.shape}")
    if channels is None:
        channels = angle_channel_mask(skeleton, truth) if len(truth) > 1 else skeleton.angle_channels()
    ang = np.abs(wrap_degrees(pred[:, channels] - truth[:, channels])).mean(axis=1)
    pt = forward_kinematics(skeleton, truth)
    pp = forward_kinematics(skeleton, pred)
    rel_t = pt[:, 1:] - pt[:, :1]
    rel_p = pp[:, 1:] - pp[:, :1]
    pos = np.linalg.norm(rel_p - rel_t, axis=-1).mean(axis=1) * 100.0
    root = np.linalg.norm((pp[:, 0] - pt[:, 0])[:, [0, 2]], axis=-1) * 100.0
    return {"angle_deg": ang, "position_cm": pos, "root_cm": root}


def _held_out_frames(n: int, train_frames, train_fraction) -> int:
    """Training frames: ``train_frames`` as given, else the one held-out rule of chaosynth."""
    if train_frames is None:
        return split_point(n, train_fraction, min_train=MOCAP_MIN_FRAMES)
    train_frames = int(train_frames)
    if not 8 <= train_frames < n:
        raise ParameterError(f"train_frames: must be in 8..{n - 1}, got {train_frames}")
    return train_frames


def held_out_errors(
    skeleton: Skeleton,
    values: ArrayLike,
    *,
    params: PredictParams,
    fps: float = MOCAP_FPS,
    train_frames: int | None = None,
    train_fraction: float = DEFAULT_TRAIN_FRACTION,
    horizons: Sequence[float] = HORIZONS,
    clamp: bool = False,
    detrend: float | Sequence[str] | None = MOCAP_DETREND,
    model_options: dict | None = None,
    blend: bool = True,
) -> dict:
    """Train on the first ``train_frames`` frames, forecast the rest, measure at ``horizons``.

    Three forecasts start from the last training frame: ``params`` as given
    (``multivariate`` unless ``params.univariate``), the same with
    ``univariate=True``, and the zero-velocity baseline (the last training
    frame repeated).

    Parameters
    ----------
    skeleton : Skeleton
    values : np.ndarray [shape=(T, C)]
    params : PredictParams
    fps : float
    train_frames : int, optional
        Training frames (e.g. ``T - 121`` to hold out 1 s at 120 fps).  Default:
        :func:`chaosynth.evaluation.protocol.split_point` of ``train_fraction``,
        the held-out split of ``chaosynth evaluate`` (``round(0.67 T)``).
    train_fraction : float
        Share of the frames trained on when ``train_frames`` is not given.
    horizons : sequence of float
        Seconds; a horizon beyond the held-out frames gives ``nan``.
    clamp : bool
        Clamp the forecasts (and the zero-velocity frame) to the ASF limits, as
        the synthesis command does; the truth is never clamped.
    detrend :
        Drift levelling of :func:`chaosynth.mocap.pipeline.level_series`
        (fitted on the training frames).
    model_options : dict, optional
        As :func:`chaosynth.mocap.pipeline.synthesize_motion`.
    blend : bool
        Blend the forecasts' loop seams, as the synthesis does.

    Returns
    -------
    dict
        ``{"train_frames", "test_frames", "horizon_frames": [...],
        "methods": {name: {"angle_deg": [...], "position_cm": [...],
        "root_cm": [...]}}}``, one value per horizon.
    """
    v = np.asarray(values, dtype=np.float64)
    n = len(v)
    n_train = _held_out_frames(n, train_frames, train_fraction)
    n_test = n - n_train
    hframes = [int(round(h * fps)) for h in horizons]
    truth = v[n_train:]
    train = v[:n_train]
    channels = angle_channel_mask(skeleton, v)
    preds = {}
    multi = replace(params, univariate=False)
    uni = replace(params, univariate=True)
    for name, p in (("multivariate", multi), ("univariate", uni)):
        src = clamp_to_limits(skeleton, train) if clamp else train
        enc, series, model, _ = fit_motion_model(skeleton, src, params=p, detrend=detrend, model_options=model_options)
        future, _ = forecast_series(model, series, n_train - 1, n_test, blend=blend, fps=fps)
        preds[name] = decode_continuation(enc, series[-1], future, src[-1], clamp=clamp)
    last = clamp_to_limits(skeleton, train[-1:]) if clamp else train[-1:]
    preds["zero-velocity"] = np.repeat(last, n_test, axis=0)
    out = {"train_frames": n_train, "test_frames": n_test, "horizons": list(horizons),
           "horizon_frames": hframes, "methods": {}}  # fmt: skip
    for name, pred in preds.items():
        err = pose_errors(skeleton, truth, pred, channels=channels)
        out["methods"][name] = {
            k: [float(e[h - 1]) if 1 <= h <= n_test else float("nan") for h in hframes] for k, e in err.items()
        }
    return out


# ------------------------------------------------------------------ long synthesis
def limit_violation(skeleton: Skeleton, values: ArrayLike, limits: ArrayLike | None = None) -> float:
    """Largest excursion (degrees or file units) of any channel beyond its limits; 0 inside.

    ``limits [shape=(C, 2)]`` default to the ASF's (e.g. pass
    :func:`~chaosynth.mocap.pipeline.observed_limits` for ``--limits observed``).
    """
    from chaosynth.mocap.pipeline import clamp_to

    v = np.asarray(values, dtype=np.float64)
    c = clamp_to_limits(skeleton, v) if limits is None else clamp_to(skeleton, v, np.asarray(limits, float))
    ang = skeleton.angle_channels()
    d = np.abs(c - v)
    d[:, ang] = np.abs(wrap_degrees(c[:, ang] - v[:, ang]))
    return float(d.max()) if d.size else 0.0


def max_joint_jump(positions: ArrayLike) -> float:
    """Largest frame-to-frame displacement of any joint (same units as ``positions``)."""
    p = np.asarray(positions, dtype=np.float64)
    if len(p) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(p, axis=0), axis=-1).max())


def stride_period(
    height_signal: ArrayLike, fps: float, *, min_period: float = 0.3, max_period: float = 3.0, relative: float = 0.85
) -> float:
    """Fundamental period (s) of a foot-height signal: the first autocorrelation peak near the highest.

    :func:`chaosynth.mocap.gait.gait_period` returns the highest peak; on a
    synthesis that repeats a two-stride loop exactly, the two-stride lag can
    edge out the stride lag.  Here the shortest-lag peak reaching ``relative``
    times the highest is taken (the same search,
    :func:`chaosynth.periodicity.autocorrelation_period`), so a whole multiple
    of the stride is not reported as the period.

    Returns
    -------
    float
        Seconds, or ``nan`` without a positive peak.
    """
    return autocorrelation_period(
        height_signal, fps, min_period=min_period, max_period=max_period, relative=relative, name="height_signal"
    )


def _windows(n: int, width: int) -> list[slice]:
    """Non-overlapping windows of ``width`` frames; a last partial one is kept if at least half a width."""
    out = [slice(a, a + width) for a in range(0, n - width + 1, width)]
    tail = n - len(out) * width
    if tail >= max(width // 2, 4) or not out:
        out.append(slice(n - min(n, max(tail, width)), n))
    return out


def long_synthesis_report(
    skeleton: Skeleton,
    source: ArrayLike,
    synth: ArrayLike,
    *,
    fps: float = MOCAP_FPS,
    start: int | None = None,
    window: int | None = None,
    detrend: float | Sequence[str] | None = None,
    clamped: bool = False,
    limits: ArrayLike | None = None,
) -> dict:
    """Check a long synthesis against its source.

    Parameters
    ----------
    skeleton : Skeleton
    source : np.ndarray [shape=(T, C)]
        The motion the model saw (e.g. the clamped input).
    synth : np.ndarray [shape=(N, C)]
        The output; frames after ``start`` are the synthesised part.
    fps : float
    start : int, optional
        Last copied frame (default ``T - 1``).
    window : int, optional
        Window in frames for the standard-deviation and speed checks (default T).
    detrend : optional
        Columns levelled in the source before its standard deviations are
        taken (as :func:`chaosynth.mocap.pipeline.level_series`; the synthesis
        levels them, e.g. ``("root.TY",)`` for a tilted floor).  Their ratio to
        the raw source is reported too (``std_ratio_raw``).
    clamped : bool
        The synthesis was clamped to the ASF limits: standard deviations are
        then compared with those of the clamped source (a channel the limits
        pin for the whole clip cannot move; channels whose spread clamping
        cuts below a quarter are left out and listed in
        ``std_pinned_channels``); everything else is always compared with
        ``source`` as given.
    limits : np.ndarray [shape=(C, 2)], optional
        The limits the synthesis should respect (default the ASF's; with
        ``--limits observed`` pass :func:`~chaosynth.mocap.pipeline.observed_limits`).

    Returns
    -------
    dict
        Measured figures, and ``passed`` (name -> bool) against :data:`LIMITS`:

        * ``limits``: every synthesised value within ``limits`` (1e-9);
        * ``bone_lengths``: largest change of a measured bone length over the
          frames (< 0.001 mm) and largest deviation from the ASF (< 0.01 mm);
        * ``gait_period``: stride period (:func:`stride_period` of both feet's
          heights) of the whole continuation and of every window within 2%
          of the source's;
        * ``std``: per encoded channel and window, std / source std in
          [0.8, 1.2] on at least 98% of the (channel, window) cells, and
          none below 0.7;
        * ``forward_speed``: net root speed of every window within 3% of the
          source's (net speed of the whole continuation also reported);
        * ``jump``: largest per-frame joint displacement, seam included, not
          above the source's;
        * ``channel_jump``: for every encoded channel, the largest per-frame
          change, seam included, at most 1.2x the source's largest;
        * ``skating``: foot skating (the balls of the feet of
          :func:`~chaosynth.mocap.gait.find_feet`) at most 1.2x the source's.
    """
    src = np.asarray(source, dtype=np.float64)
    out = np.asarray(synth, dtype=np.float64)
    t = len(src)
    start = t - 1 if start is None else int(start)
    width = int(window) if window else t
    cont = out[start + 1 :]
    if len(cont) < 8:
        raise ParameterError(f"synth: needs at least 8 frames after start={start}, got {len(cont)}")
    names = joint_names(skeleton)
    ps = forward_kinematics(skeleton, src)
    po = forward_kinematics(skeleton, out)
    pc = po[start + 1 :]
    rep: dict = {"source_frames": t, "synth_frames": len(out), "window_frames": width}

    rep["limit_violation"] = limit_violation(skeleton, cont, limits)
    rep["source_limit_violation"] = limit_violation(skeleton, src)
    lengths = bone_lengths(skeleton, po)
    rep["bone_length_dev_mm"] = float(np.abs(lengths - bone_lengths(skeleton)[None]).max() * 1000.0)
    rep["bone_length_range_mm"] = float(np.ptp(lengths, axis=0).max() * 1000.0)

    wins = _windows(len(cont), width)
    from chaosynth.mocap.gait import find_feet

    feet, balls = find_feet(skeleton)
    rep["feet"] = [list(f) for f in feet]
    fh_s = foot_heights(ps, names, feet)
    fh_c = foot_heights(pc, names, feet)
    per_s = stride_period(fh_s, fps)
    per_c = stride_period(fh_c, fps)
    per_w = [stride_period(fh_c[w], fps) for w in wins]
    rep["gait_period_source_s"] = per_s
    rep["gait_period_synth_s"] = per_c
    rep["gait_period_windows_s"] = per_w
    rel = [abs(p / per_s - 1.0) for p in [per_c, *per_w]]
    rep["gait_period_worst_rel"] = float(np.max(rel)) if np.all(np.isfinite(rel)) else float("nan")

    basis = clamp_to_limits(skeleton, src) if clamped else src
    enc = MotionEncoding.fit(skeleton, basis)
    es = enc.encode(basis)
    ec = enc.encode(out)[start + 1 :]
    lev, levelled = level_series(es, enc.series_names, len(es) - 1, detrend)
    sd_s = lev.std(axis=0)
    ratios = np.array([ec[w].std(axis=0) / np.where(sd_s > 0, sd_s, 1.0) for w in wins])
    keep = np.ones(ratios.shape[1], dtype=bool)
    if clamped:
        # Channels the limits pin for most of the clip (e.g. a thumb beyond its range in 303 of 306
        # frames) keep a sliver of spread in the clamped source; their ratio says nothing.
        keep = es.std(axis=0) >= 0.25 * enc.encode(src).std(axis=0)
    rep["std_pinned_channels"] = [n for n, k in zip(enc.series_names, keep) if not k]
    ratios = ratios[:, keep]
    kept_names = [n for n, k in zip(enc.series_names, keep) if k]
    if levelled:
        raw_sd = es.std(axis=0)
        rep["std_ratio_raw"] = {
            n: float(min(ec[w][:, i].std() for w in wins) / raw_sd[i])
            for i, n in enumerate(enc.series_names)
            if n in levelled
        }
    rep["std_ratio_min"] = float(ratios.min())
    rep["std_ratio_max"] = float(ratios.max())
    lo_i = np.unravel_index(ratios.argmin(), ratios.shape)
    hi_i = np.unravel_index(ratios.argmax(), ratios.shape)
    rep["std_ratio_min_channel"] = kept_names[lo_i[1]]
    rep["std_ratio_max_channel"] = kept_names[hi_i[1]]
    lo, hi = LIMITS["std_ratio"]
    rep["std_ratio_fail_fraction"] = float(np.mean((ratios < lo) | (ratios > hi)))

    v_s = forward_speed(ps, fps)
    v_w = [forward_speed(pc[w], fps) for w in wins]
    rep["forward_speed_source"] = v_s
    rep["forward_speed_synth"] = forward_speed(pc, fps)
    rep["forward_speed_windows"] = v_w
    rep["forward_speed_worst_rel"] = float(np.max([abs(v / v_s - 1.0) for v in v_w]))

    rep["jump_source_cm"] = max_joint_jump(ps) * 100.0
    rep["jump_synth_cm"] = max_joint_jump(po[start:]) * 100.0
    dsrc = np.abs(np.diff(es, axis=0)).max(axis=0)
    dsyn = np.abs(np.diff(enc.encode(out)[start:], axis=0)).max(axis=0)
    cj = dsyn / np.where(dsrc > 0, dsrc, np.inf)
    rep["channel_jump_ratio"] = float(cj.max())
    rep["channel_jump_channel"] = enc.series_names[int(cj.argmax())]

    rep["skating_source"] = foot_skating(ps, names, fps, feet=balls)
    rep["skating_synth"] = foot_skating(pc, names, fps, feet=balls)

    rep["passed"] = {
        "limits": rep["limit_violation"] <= 1e-9,
        "bone_lengths": rep["bone_length_range_mm"] < 1e-3 and rep["bone_length_dev_mm"] < 1e-2,
        "gait_period": bool(rep["gait_period_worst_rel"] <= LIMITS["gait_period_rel"]),
        "std": bool(
            rep["std_ratio_fail_fraction"] <= LIMITS["std_ratio_fail_fraction"]
            and rep["std_ratio_min"] >= LIMITS["std_ratio_floor"]
        ),
        "forward_speed": bool(rep["forward_speed_worst_rel"] <= LIMITS["forward_speed_rel"]),
        "jump": bool(rep["jump_synth_cm"] <= rep["jump_source_cm"]),
        "channel_jump": bool(rep["channel_jump_ratio"] <= LIMITS["channel_jump_ratio"]),
        "skating": bool(rep["skating_synth"] <= LIMITS["skating_ratio"] * rep["skating_source"]),
    }
    return rep
