"""Compare forecasting methods on one input, three ways (pure: arrays in, figures out).

Every method gets the same split and the same protocols:

held-out continuation (the headline)
    Train on the first ``train_fraction`` of the frames, roll out from the last
    training state, and compare with the true remaining frames at horizons of
    1, 5, 10, 25 frames and the whole remainder (cumulative: the figure at h is
    over the first h forecast frames).  Videos: MSE on the 0-255 scale, PSNR,
    SSIM; motion capture: joint-angle error (degrees) and root-relative
    joint-position error (cm); series: NRMSE.  Plus the valid prediction time:
    leading frames whose error stays below half the truth's temporal spread
    (:func:`chaosynth.metrics.valid_prediction_time`).
long synthesis
    Train on the whole input and synthesize to ``length`` times its length.  No
    truth exists, so the continuation's statistics are compared with the
    source's: windowed temporal std and mean drift, seams, jumps, saturation,
    near-copies, and spectrum/histogram distances as ratios to the distance
    between the source's own halves (1.0 = as close as the source is to itself)
    -- :func:`chaosynth.metrics.texture_report`; for videos also the
    appearance of the synthesized frames (grain, seam score, structure,
    off-palette colour: :func:`chaosynth.metrics.appearance_report`); for motion capture
    :func:`chaosynth.mocap.quality.long_synthesis_report`.
in-sample (the paper's Tables 1-2)
    Train on the whole input, synthesize from an early training state
    (:func:`in_sample_start`) and compare with the source frames that follow.
    A copy of the input scores 0 (so does the ``loop`` baseline, and a kernel
    model with one neighbour): these figures say nothing about frames after the
    clip.

Inputs are videos (uint8 ``(T, H, W, C)``, through
:func:`chaosynth.texture.pipeline.synthesize_texture`), motion-capture values
with their skeleton (through :mod:`chaosynth.mocap.pipeline`), or plain series
``(T, C)``.  Each method is a :class:`~chaosynth.params.PredictParams`; the
caller chooses them (the CLI builds them from each command's defaults).

The result is an :class:`Evaluation`: a JSON-ready ``summary`` (stable keys:
``train_frames``, ``heldout``, ``long``, ``in_sample``) and, with
``keep_outputs``, the synthesized arrays for pictures and clips.
"""

from __future__ import annotations

import inspect
import math
import time
from dataclasses import asdict, dataclass, field
from typing import Callable, Mapping

import numpy as np

from chaosynth import metrics as M
from chaosynth.errors import ChaosynthError, ParameterError
from chaosynth.jsonsafe import jsonable
from chaosynth.params import PredictParams
from chaosynth.pixels import to_uint8
from chaosynth.presets import KERNEL_OVERLAP, KERNEL_PATCH, MOCAP_FPS, MOCAP_MIN_FRAMES, TEXTURE_MIN_FRAMES

__all__ = [
    "DEFAULT_LENGTH",
    "DEFAULT_TRAIN_FRACTION",
    "Evaluation",
    "HORIZONS",
    "check_fraction",
    "check_length",
    "evaluate_motion",
    "evaluate_series",
    "evaluate_video",
    "in_sample_start",
    "prepare_frames",
    "split_point",
    "table",
    "format_table",
]

DEFAULT_TRAIN_FRACTION = 0.67
DEFAULT_LENGTH = 3.0
#: Held-out horizons in frames ("all" = the whole remainder), per kind of input.
HORIZONS = {
    "video": (1, 5, 10, 25, "all"),
    "mocap": (1, 5, 10, 25, 60, 120, "all"),  # 60 / 120 frames = 0.5 / 1 s at 120 fps
    "series": (1, 5, 10, 25, 50, 100, "all"),
}
#: Fewest training frames per kind (the embedding needs a few cycles).
MIN_TRAIN = {"video": TEXTURE_MIN_FRAMES, "mocap": MOCAP_MIN_FRAMES, "series": 16}
VALID_THRESHOLD = 0.5
#: Smallest frame side with appearance figures (SSIM's 7x7 window).
APPEARANCE_MIN_SIDE = 7

Progress = Callable[[str, int, int], None]


def _kernel_span_fraction() -> float:
    from chaosynth.predict.kernel import KernelPredictor

    return float(inspect.signature(KernelPredictor).parameters["max_span_fraction"].default)


def in_sample_start(n_frames: int) -> int:
    """First training state every method can start from: ``floor(0.34 T)``.

    The kernel model caps its embedding span at ``max_span_fraction`` (0.34) of
    the input, so frame ``floor(0.34 T)`` is a full state of every patch and
    channel; baselines start there too, so all methods are scored on the same
    frames ``floor(0.34 T) + 1 .. T - 1``.
    """
    return int(math.floor(_kernel_span_fraction() * int(n_frames)))


def check_fraction(train_fraction) -> float:
    """The train fraction as a float strictly between 0 and 1 (else ParameterError)."""
    try:
        f = float(train_fraction)
    except (TypeError, ValueError):
        raise ParameterError(f"train fraction: expected a number in (0, 1), got {train_fraction!r}") from None
    if not (math.isfinite(f) and 0.0 < f < 1.0):
        raise ParameterError(f"train fraction: must be strictly between 0 and 1, got {train_fraction!r}")
    return f


def split_point(n_frames: int, train_fraction: float, *, min_train: int = 12) -> int:
    """Training frames of the held-out split: ``round(train_fraction * T)``.

    Raises
    ------
    ParameterError
        If the fraction is not strictly between 0 and 1, or leaves fewer than
        ``min_train`` training frames or no held-out frame.
    """
    f = check_fraction(train_fraction)
    n = int(n_frames)
    k = int(round(f * n))
    if k < min_train:
        raise ParameterError(
            f"train fraction {f:g} of {n} frames leaves {k} training frame(s); at least {min_train} are needed"
        )
    if k >= n:
        raise ParameterError(f"train fraction {f:g} of {n} frames leaves no held-out frame")
    return k


def check_length(length: float) -> float:
    """The long-synthesis length factor as a float > 1 (else ParameterError)."""
    try:
        x = float(length)
    except (TypeError, ValueError):
        raise ParameterError(f"length: expected a number > 1, got {length!r}") from None
    if not (math.isfinite(x) and x > 1.0):
        raise ParameterError(f"length: the long synthesis must be longer than the input (> 1), got {length!r}")
    return x


def _check_methods(methods: Mapping[str, PredictParams]) -> dict[str, PredictParams]:
    if not methods:
        raise ParameterError("methods: give at least one method")
    out = {}
    for name, p in methods.items():
        if not isinstance(p, PredictParams):
            raise ParameterError(f"methods: {name!r} must map to PredictParams, got {type(p).__name__}")
        out[str(name)] = p
    return out


def _key(h) -> str:
    return str(h)


def _cumulative(per_frame: np.ndarray, horizons) -> dict:
    """Mean of a per-frame error over the first h frames, per horizon (None beyond the data)."""
    n = len(per_frame)
    out = {}
    for h in horizons:
        m = n if h == "all" else int(h)
        out[_key(h)] = float(np.mean(per_frame[:m])) if m <= n else None
    return out


def _tidy(value):
    return jsonable(value)


@dataclass
class Evaluation:
    """What :func:`evaluate_video` / :func:`evaluate_motion` / :func:`evaluate_series` return.

    Attributes
    ----------
    kind : {"video", "mocap", "series"}
    summary : dict
        JSON-ready figures (see the module docstring).
    source : np.ndarray
        The evaluated input (frames, AMC values or series) after preparation.
    heldout_truth : np.ndarray
        The true held-out frames.
    curves : dict
        ``{method: {figure: per-frame array}}`` of the held-out forecasts.
    heldout, long, in_sample : dict of np.ndarray
        With ``keep_outputs``: per method the held-out forecast, the long
        output's continuation (frames after the source) and the in-sample
        synthesis (frames after :func:`in_sample_start`).
    skeleton : Skeleton or None
    fps : float
    """

    kind: str
    summary: dict
    source: np.ndarray
    heldout_truth: np.ndarray
    curves: dict = field(default_factory=dict)
    heldout: dict = field(default_factory=dict)
    long: dict = field(default_factory=dict)
    in_sample: dict = field(default_factory=dict)
    skeleton: object = None
    fps: float = 25.0
    names: list = field(default_factory=list)


def _method_dict(p: PredictParams) -> dict:
    d = asdict(p)
    if p.method != "kernel":
        d = {k: d[k] for k in ("method", "n_components", "seed")}
    return _tidy(d)


def _base_summary(kind, n, n_train, length_n, s0, methods, train_fraction, horizons) -> dict:
    return {
        "kind": kind,
        "frames": int(n),
        "train_fraction": float(train_fraction),
        "train_frames": int(n_train),
        "test_frames": int(n - n_train),
        "horizons": [_key(h) for h in horizons],
        "long_frames": int(length_n),
        "in_sample_start": int(s0),
        "in_sample_frames": int(n - s0 - 1),
        "methods": {m: _method_dict(p) for m, p in methods.items()},
        "heldout": {},
        "long": {},
        "in_sample": {},
        "errors": {},
        "notes": [
            "held-out: trained on the first train_frames frames, rolled out from the last training frame; "
            "figures at horizon h are over the first h forecast frames",
            "long: trained on the whole input; ratios compare the continuation with the source as the source's "
            "two halves compare with each other (1.0 = as close as the source is to itself)",
            "in-sample (the paper's Tables 1-2): trained on the whole input and synthesized from frame "
            "in_sample_start; copying the input scores 0, so this says nothing about frames after the clip",
        ],
    }


def _run(summary: dict, section: str, name: str, fn):
    """Run one protocol of one method; a ChaosynthError is recorded, not raised."""
    t0 = time.perf_counter()
    try:
        res = fn()
    except ChaosynthError as exc:
        summary["errors"].setdefault(name, {})[section] = str(exc)
        summary[section][name] = None
        return None
    if isinstance(res, tuple):
        entry, arr = res
    else:
        entry, arr = res, None
    entry["seconds"] = round(time.perf_counter() - t0, 3)
    summary[section][name] = _tidy(entry)
    return arr


def _stage(on_progress: Progress | None, label: str):
    if on_progress is None:
        return None
    return lambda done, total: on_progress(label, done, total)


# --------------------------------------------------------------------------- video


def prepare_frames(frames: np.ndarray, *, crop=None, downscale: int = 1, max_frames: int | None = None,
                   gray: bool = False) -> tuple[np.ndarray, list[str]]:
    """Crop, block-average and shorten a clip before evaluation; says what it did.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)] uint8
    crop : (row, col, height, width), optional
        Window kept (applied first, in input pixels).
    downscale : int
        Average ``downscale x downscale`` blocks (after the crop; a remainder
        row/column is dropped).
    max_frames : int, optional
        Keep only the first frames.
    gray : bool
        Only recorded here (the reader converts); listed in the notes.

    Returns
    -------
    frames : np.ndarray [shape=(T', H', W', C)] uint8
    notes : list of str
        One human-readable line per change.
    """
    if frames.ndim != 4 or frames.dtype != np.uint8:
        raise ParameterError(f"frames: expected uint8 (T, H, W, C), got {frames.dtype} {frames.shape}")
    t, h, w, c = frames.shape
    notes = []
    if gray:
        notes.append("converted to grey (ITU-R BT.601 luma)")
    if max_frames is not None:
        m = int(max_frames)
        if m < 1:
            raise ParameterError(f"max frames: must be >= 1, got {max_frames}")
        if m < t:
            frames = frames[:m]
            notes.append(f"first {m} of {t} frames")
    if crop is not None:
        try:
            r, col, hh, ww = (int(v) for v in crop)
        except (TypeError, ValueError):
            raise ParameterError(f"crop: expected ROW,COL,HEIGHT,WIDTH, got {crop!r}") from None
        if r < 0 or col < 0 or hh < 1 or ww < 1 or r + hh > h or col + ww > w:
            raise ParameterError(
                f"crop {r},{col},{hh},{ww}: the window must lie inside the {h}x{w} (HxW) frame"
            )
        frames = frames[:, r : r + hh, col : col + ww]
        notes.append(f"cropped to rows {r}..{r + hh - 1}, columns {col}..{col + ww - 1} ({hh}x{ww})")
    f = int(downscale)
    if f < 1:
        raise ParameterError(f"downscale: must be an integer >= 1, got {downscale}")
    if f > 1:
        t2, h2, w2, c2 = frames.shape
        hh, ww = (h2 // f) * f, (w2 // f) * f
        if hh < f or ww < f:
            raise ParameterError(f"downscale {f}: larger than the {h2}x{w2} frame")
        x = frames[:, :hh, :ww].astype(np.float32).reshape(t2, hh // f, f, ww // f, f, c2).mean(axis=(2, 4))
        frames = to_uint8(x)
        notes.append(f"downscaled {f}x by {f}x{f} block means to {hh // f}x{ww // f}")
    return np.ascontiguousarray(frames), notes


def evaluate_video(
    frames: np.ndarray,
    methods: Mapping[str, PredictParams],
    *,
    train_fraction: float = DEFAULT_TRAIN_FRACTION,
    length: float = DEFAULT_LENGTH,
    patch: int | None = None,
    overlap: int | None = None,
    executor=None,
    on_progress: Progress | None = None,
    keep_outputs: bool = False,
) -> Evaluation:
    """All three protocols on a dynamic-texture clip.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)] uint8
    methods : mapping of str to PredictParams
        Label -> settings, passed to :func:`~chaosynth.texture.pipeline.synthesize_texture`
        (the kernel model works per patch, baselines on whole frames).
    train_fraction : float
        Share of the frames the held-out model is trained on, in (0, 1).
    length : float
        Long output length as a multiple of T (> 1).
    patch, overlap : int
        Patch grid of the kernel model.  Its border lines are used for the
        seam figures of every method (a baseline's seams are then a control).
    executor : concurrent.futures.Executor, optional
        Runs the kernel model's patches.
    on_progress : callable, optional
        ``on_progress(stage_label, done, total)``.
    keep_outputs : bool
        Keep the synthesized frames in the result (for reports).

    Returns
    -------
    Evaluation
        ``summary["heldout"][m]`` holds ``mse``/``psnr``/``ssim``/``nrmse`` keyed
        by horizon (``"1"``, ``"5"``, ``"10"``, ``"25"``, ``"all"``; None beyond
        the held-out frames) and ``valid_time`` (frames);
        ``summary["long"][m]`` the :func:`~chaosynth.metrics.texture_report`
        and (frames of at least 7x7) the :func:`~chaosynth.metrics.appearance_report`
        keys (``grain``, ``grain_first``, ``seam_score``, ``structure_ratio``,
        ``off_palette``, ...);
        ``summary["in_sample"][m]`` ``mse``/``psnr``.
    """
    from chaosynth.texture.patches import PatchGrid
    from chaosynth.texture.pipeline import synthesize_texture

    if frames.ndim != 4 or frames.dtype != np.uint8:
        raise ParameterError(f"frames: expected uint8 (T, H, W, C), got {frames.dtype} {frames.shape}")
    methods = _check_methods(methods)
    t, h, w, c = frames.shape
    n_train = split_point(t, train_fraction, min_train=MIN_TRAIN["video"])
    length = check_length(length)
    n_long = max(t + 2, int(round(length * t)))
    s0 = in_sample_start(t)
    horizons = HORIZONS["video"]
    summary = _base_summary("video", t, n_train, n_long, s0, methods, train_fraction, horizons)
    summary["size"] = [int(h), int(w), int(c)]
    # the kernel model's grid (coherent output moves its grid every frame: no fixed border lines)
    kp = KERNEL_PATCH if patch is None else int(patch)
    ko = KERNEL_OVERLAP if overlap is None else int(overlap)
    summary["patch"], summary["overlap"] = kp, ko
    borders = PatchGrid(h, w, patch=kp, overlap=ko).border_lines()
    has_borders = bool(borders[0] or borders[1])
    truth = frames[n_train:]
    ev = Evaluation("video", summary, frames, truth)

    for name, p in methods.items():
        def heldout(p=p, name=name):
            new, _ = synthesize_texture(frames[:n_train], t - n_train, params=p, patch=patch, overlap=overlap,
                                        executor=executor, on_progress=_stage(on_progress, f"held-out {name}"))
            tab = M.horizon_errors(truth, new, horizons)
            entry = {fig: {_key(hz): (tab[hz][fig] if hz in tab else None) for hz in horizons}
                     for fig in ("mse", "psnr", "ssim", "nrmse")}
            entry["valid_time"] = M.valid_prediction_time(truth, new, VALID_THRESHOLD)
            ev.curves[name] = M.per_frame_errors(truth, new)
            return entry, new

        pred = _run(summary, "heldout", name, heldout)
        if keep_outputs and pred is not None:
            ev.heldout[name] = pred

        def long(p=p, name=name):
            new, _ = synthesize_texture(frames, n_long - t, params=p, patch=patch, overlap=overlap,
                                        executor=executor, on_progress=_stage(on_progress, f"long {name}"))
            full = np.concatenate([frames, new], axis=0)
            rep = M.texture_report(frames, full, n_source=t, patch_borders=borders if has_borders else None)
            if min(h, w) >= APPEARANCE_MIN_SIDE:
                rep.update(M.appearance_report(frames, new))
            return rep, new

        new = _run(summary, "long", name, long)
        if keep_outputs and new is not None:
            ev.long[name] = new

        def in_sample(p=p, name=name):
            new, _ = synthesize_texture(frames, t - s0 - 1, params=p, patch=patch, overlap=overlap, start=s0,
                                        executor=executor, on_progress=_stage(on_progress, f"in-sample {name}"))
            m = M.mse(frames[s0 + 1 :], new)
            return {"mse": m, "psnr": M._psnr_from_mse(m, 255.0)}, new

        new = _run(summary, "in_sample", name, in_sample)
        if keep_outputs and new is not None:
            ev.in_sample[name] = new
    return ev


# --------------------------------------------------------------------------- motion capture


def _root_relative(skeleton, values) -> np.ndarray:
    from chaosynth.mocap.skeleton import forward_kinematics

    pos = forward_kinematics(skeleton, values)
    return (pos[:, 1:] - pos[:, :1]).reshape(len(pos), -1)


def _encoded_video(series: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Encoded motion as a (T, 1, K, 1) 'video' in units of the reference's per-channel std."""
    sd = ref.std(axis=0)
    sd = np.where(sd > 0, sd, 1.0)
    return ((series - ref.mean(axis=0)) / sd)[:, None, :, None]


def evaluate_motion(
    skeleton,
    values: np.ndarray,
    methods: Mapping[str, PredictParams],
    *,
    fps: float = MOCAP_FPS,
    train_fraction: float = DEFAULT_TRAIN_FRACTION,
    length: float = DEFAULT_LENGTH,
    synth_options: Mapping | None = None,
    on_progress: Progress | None = None,
    keep_outputs: bool = False,
) -> Evaluation:
    """All three protocols on a motion-capture trial (AMC values of ``skeleton``).

    Every forecast is :func:`chaosynth.mocap.pipeline.synthesize_motion` with
    its defaults (what the mocap command writes: encoding, model, decoding,
    joint limits), ``synth_options`` passed through:

    * held-out: fitted on the first ``train_frames`` frames and continued to
      ``T`` frames, scored against the recorded frames with
      :func:`chaosynth.mocap.quality.pose_errors`: ``angle_deg`` (moving bone
      rotation channels), ``position_cm`` (root-relative joints), ``root_cm``
      (ground-plane root), each by horizon; ``valid_time`` is counted on the
      root-relative joint positions (``valid_seconds`` the same in seconds);
    * long: fitted on the whole trial, judged by
      :func:`chaosynth.mocap.quality.long_synthesis_report` plus the share of
      near-copies of source poses and the spectrum ratio, both on the encoded
      channels in units of their source std;
    * in-sample: fitted on the whole trial, continued from
      :func:`in_sample_start`: mean ``angle_deg``/``position_cm``.

    ``last`` repeats the last encoded row: the pose freezes (the zero-velocity
    baseline of the motion-prediction literature, for angles and root-relative
    positions) while the root keeps its last ground velocity.
    """
    from chaosynth.mocap.motion import MotionEncoding
    from chaosynth.mocap.pipeline import synthesize_motion
    from chaosynth.mocap.quality import angle_channel_mask, long_synthesis_report, pose_errors

    v = np.asarray(values, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != skeleton.n_channels:
        raise ParameterError(f"values: expected shape (T, {skeleton.n_channels}), got {v.shape}")
    methods = _check_methods(methods)
    opts = dict(synth_options or {})
    if "fps" in inspect.signature(synthesize_motion).parameters:
        opts.setdefault("fps", float(fps))
    t = len(v)
    n_train = split_point(t, train_fraction, min_train=MIN_TRAIN["mocap"])
    length = check_length(length)
    n_long = max(t + 9, int(round(length * t)))
    s0 = in_sample_start(t)
    horizons = HORIZONS["mocap"]
    summary = _base_summary("mocap", t, n_train, n_long, s0, methods, train_fraction, horizons)
    summary["fps"] = float(fps)
    summary["channels"] = int(v.shape[1])
    truth = v[n_train:]
    channels = angle_channel_mask(skeleton, v)
    truth_rel = _root_relative(skeleton, truth)
    ev = Evaluation("mocap", summary, v, truth, skeleton=skeleton, fps=float(fps))

    def synth(vals, n_total, p, **kw):
        out, _ = synthesize_motion(vals, n_total, skeleton=skeleton, params=p, **{**opts, **kw})
        return out

    for name, p in methods.items():
        def heldout(p=p, name=name):
            if on_progress:
                on_progress(f"held-out {name}", 0, 1)
            pred = synth(v[:n_train], t, p)[n_train:]
            err = pose_errors(skeleton, truth, pred, channels=channels)
            entry = {k: _cumulative(e, horizons) for k, e in err.items()}
            entry["valid_time"] = M.valid_prediction_time(truth_rel, _root_relative(skeleton, pred), VALID_THRESHOLD)
            entry["valid_seconds"] = entry["valid_time"] / float(fps)
            ev.curves[name] = err
            return entry, pred

        pred = _run(summary, "heldout", name, heldout)
        if keep_outputs and pred is not None:
            ev.heldout[name] = pred

        def long(p=p, name=name):
            if on_progress:
                on_progress(f"long {name}", 0, 1)
            out = synth(v, n_long, p)
            src = out[:t]
            rep = long_synthesis_report(skeleton, src, out, fps=fps)
            enc = MotionEncoding.fit(skeleton, src)
            es = enc.encode(src)
            eo = enc.encode(out)[t:]
            sv, ov = _encoded_video(es, es), _encoded_video(eo, es)
            copies = M.near_copies(sv, ov)
            rep["near_copy_fraction"] = copies["fraction"]
            rep["near_copy_longest_run"] = copies["longest_run"]
            nper = max(4, min(64, t // 2, len(eo)))
            spec = M.spectrum_distance(sv, ov, nperseg=nper)
            spec_self = M.self_reference(sv, M.spectrum_distance, nperseg=nper)
            rep["spectrum_distance"], rep["spectrum_self"] = spec, spec_self
            rep["spectrum_ratio"] = M._ratio(spec, spec_self)
            return rep, out[t:]

        new = _run(summary, "long", name, long)
        if keep_outputs and new is not None:
            ev.long[name] = new

        def in_sample(p=p, name=name):
            if on_progress:
                on_progress(f"in-sample {name}", 0, 1)
            pred = synth(v, t, p, start=s0)[s0 + 1 :]
            err = pose_errors(skeleton, v[s0 + 1 :], pred, channels=channels)
            return {k: float(e.mean()) for k, e in err.items()}, pred

        new = _run(summary, "in_sample", name, in_sample)
        if keep_outputs and new is not None:
            ev.in_sample[name] = new
    return ev


# --------------------------------------------------------------------------- series


def _as_grey_levels(x: np.ndarray, lo: np.ndarray, span: np.ndarray) -> np.ndarray:
    """Series mapped so the source's range is 0..255, as a (T, 1, C, 1) 'video'."""
    return ((x - lo) / span * 255.0)[:, None, :, None]


def evaluate_series(
    values: np.ndarray,
    methods: Mapping[str, PredictParams],
    *,
    train_fraction: float = DEFAULT_TRAIN_FRACTION,
    length: float = DEFAULT_LENGTH,
    on_progress: Progress | None = None,
    keep_outputs: bool = False,
) -> Evaluation:
    """All three protocols on a plain multivariate series ``(T, C)``.

    Held-out: ``mse`` (series units squared) and ``nrmse`` (RMSE over the
    held-out truth's temporal sigma: 1.0 = no better than its mean) by horizon,
    and ``valid_time``.  Long: :func:`~chaosynth.metrics.texture_report` on the
    series mapped so the source's range of each channel is 0..255 (so
    ``saturation_excess`` counts values at or beyond the source's extremes and
    the histogram distance is in 1/255 of the range).  In-sample: ``mse`` and
    ``nrmse`` (over the source's sigma).
    """
    x = np.asarray(values, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2:
        raise ParameterError(f"values: expected shape (T, C), got {x.shape}")
    methods = _check_methods(methods)
    t = len(x)
    n_train = split_point(t, train_fraction, min_train=MIN_TRAIN["series"])
    length = check_length(length)
    n_long = max(t + 2, int(round(length * t)))
    s0 = in_sample_start(t)
    horizons = HORIZONS["series"]
    summary = _base_summary("series", t, n_train, n_long, s0, methods, train_fraction, horizons)
    summary["channels"] = int(x.shape[1])
    truth = x[n_train:]
    lo = x.min(axis=0)
    span = np.where(np.ptp(x, axis=0) > 0, np.ptp(x, axis=0), 1.0)
    ev = Evaluation("series", summary, x, truth)

    for name, p in methods.items():
        def heldout(p=p, name=name):
            if on_progress:
                on_progress(f"held-out {name}", 0, 1)
            pred = p.build().fit(x[:n_train]).forecast(t - n_train, start=n_train - 1)
            tab = M.horizon_errors(truth, pred, horizons, with_ssim=False)
            entry = {fig: {_key(hz): (tab[hz][fig] if hz in tab else None) for hz in horizons}
                     for fig in ("mse", "nrmse")}
            entry["valid_time"] = M.valid_prediction_time(truth, pred, VALID_THRESHOLD)
            ev.curves[name] = M.per_frame_errors(truth, pred, with_ssim=False)
            return entry, pred

        pred = _run(summary, "heldout", name, heldout)
        if keep_outputs and pred is not None:
            ev.heldout[name] = pred

        def long(p=p, name=name):
            if on_progress:
                on_progress(f"long {name}", 0, 1)
            new = p.build().fit(x).forecast(n_long - t)
            full = np.concatenate([x, new], axis=0)
            rep = M.texture_report(_as_grey_levels(x, lo, span), _as_grey_levels(full, lo, span), n_source=t)
            return rep, new

        new = _run(summary, "long", name, long)
        if keep_outputs and new is not None:
            ev.long[name] = new

        def in_sample(p=p, name=name):
            if on_progress:
                on_progress(f"in-sample {name}", 0, 1)
            pred = p.build().fit(x).forecast(t - s0 - 1, start=s0)
            ref = x[s0 + 1 :]
            m = M.mse(ref, pred)
            sigma = float(np.sqrt(x.var(axis=0).mean()))
            return {"mse": m, "nrmse": M._ratio(math.sqrt(m), sigma)}, pred

        new = _run(summary, "in_sample", name, in_sample)
        if keep_outputs and new is not None:
            ev.in_sample[name] = new
    return ev


# --------------------------------------------------------------------------- table


def _fmt(x, spec: str = ".1f") -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return "inf" if x > 0 else "-inf"
    return format(x, spec)


def _g(entry, *path):
    for p in path:
        if entry is None:
            return None
        entry = entry.get(p) if isinstance(entry, dict) else None
    return entry


def _columns(kind: str):
    """(group, header, getter) of each table column, per kind of input."""
    H, L, S = "held-out", "long", "in-sample"
    if kind == "video":
        cols = [(H, f"MSE@{h}", lambda e, h=h: _fmt(_g(e["heldout"], "mse", h))) for h in ("1", "5", "10", "25", "all")]
        cols += [
            (H, "PSNR@all", lambda e: _fmt(_g(e["heldout"], "psnr", "all"), ".2f")),
            (H, "SSIM@10", lambda e: _fmt(_g(e["heldout"], "ssim", "10"), ".3f")),
            (H, "SSIM@all", lambda e: _fmt(_g(e["heldout"], "ssim", "all"), ".3f")),
            (H, "valid", lambda e: _fmt(_g(e["heldout"], "valid_time"), "d")),
        ]
    elif kind == "mocap":
        cols = [(H, f"ang@{h}", lambda e, h=h: _fmt(_g(e["heldout"], "angle_deg", h), ".2f")) for h in ("1", "10", "60", "all")]
        cols += [(H, f"pos@{h}", lambda e, h=h: _fmt(_g(e["heldout"], "position_cm", h), ".2f")) for h in ("10", "60", "all")]
        cols += [(H, "valid", lambda e: _fmt(_g(e["heldout"], "valid_time"), "d"))]
    else:
        cols = [(H, f"NRMSE@{h}", lambda e, h=h: _fmt(_g(e["heldout"], "nrmse", h), ".3f"))
                for h in ("1", "10", "25", "50", "100", "all")]
        cols += [(H, "valid", lambda e: _fmt(_g(e["heldout"], "valid_time"), "d"))]

    def std_range(e):
        lo, hi = _g(e["long"], "std_ratio_min"), _g(e["long"], "std_ratio_max")
        return "-" if lo is None else f"{lo:.2f}-{hi:.2f}"

    if kind == "mocap":
        def rel(key, src):
            def get(e):
                a, b = _g(e["long"], key), _g(e["long"], src)
                return "-" if a is None or b is None else _fmt(M._ratio(a, b), ".2f")
            return get

        cols += [
            (L, "gait%", lambda e: _fmt(None if _g(e["long"], "gait_period_worst_rel") is None
                                        else 100 * _g(e["long"], "gait_period_worst_rel"), ".1f")),
            (L, "std", std_range),
            (L, "speed%", lambda e: _fmt(None if _g(e["long"], "forward_speed_worst_rel") is None
                                         else 100 * _g(e["long"], "forward_speed_worst_rel"), ".1f")),
            (L, "jump×", rel("jump_synth_cm", "jump_source_cm")),
            (L, "skate×", rel("skating_synth", "skating_source")),
            (L, "copy%", lambda e: _fmt(None if _g(e["long"], "near_copy_fraction") is None
                                        else 100 * _g(e["long"], "near_copy_fraction"), ".0f")),
            (L, "spec×", lambda e: _fmt(_g(e["long"], "spectrum_ratio"), ".2f")),
            (S, "ang", lambda e: _fmt(_g(e["in_sample"], "angle_deg"), ".2f")),
            (S, "pos", lambda e: _fmt(_g(e["in_sample"], "position_cm"), ".2f")),
        ]
        return cols
    cols += [
        (L, "std", std_range),
        (L, "drift", lambda e: _fmt(_g(e["long"], "mean_drift_max"), ".2f")),
        (L, "sat%", lambda e: _fmt(None if _g(e["long"], "saturation_excess") is None
                                   else 100 * _g(e["long"], "saturation_excess"), "+.1f")),
    ]
    if kind == "video":
        def worst_first(e):
            g = _g(e["long"], "grain_first")
            g = [x for x in g if x is not None] if g else []
            return _fmt(max(g, key=lambda x: abs(x - 1.0)), ".2f") if g else "-"

        cols += [
            (L, "seam±", lambda e: _fmt(_g(e["long"], "seam_ratio_change"), "+.2f")),
            (L, "jumps", lambda e: _fmt(_g(e["long"], "jump_count_above_max"), "d")),
            (L, "grain", lambda e: _fmt(_g(e["long"], "grain"), ".2f")),
            (L, "grain1-5", worst_first),
            (L, "seam×", lambda e: _fmt(_g(e["long"], "seam_score"), ".2f")),
            (L, "struct", lambda e: _fmt(_g(e["long"], "structure_ratio"), ".2f")),
            (L, "colour%", lambda e: _fmt(None if _g(e["long"], "off_palette") is None
                                          else 100 * _g(e["long"], "off_palette"), ".2f")),
        ]
    cols += [
        (L, "copy%", lambda e: _fmt(None if _g(e["long"], "near_copy_fraction") is None
                                    else 100 * _g(e["long"], "near_copy_fraction"), ".0f")),
        (L, "spec×", lambda e: _fmt(_g(e["long"], "spectrum_ratio"), ".2f")),
        (L, "hist×", lambda e: _fmt(_g(e["long"], "histogram_ratio"), ".2f")),
    ]
    if kind == "video":
        cols += [(S, "MSE", lambda e: _fmt(_g(e["in_sample"], "mse")))]
    else:
        cols += [(S, "NRMSE", lambda e: _fmt(_g(e["in_sample"], "nrmse"), ".3f"))]
    return cols


#: What each column means, for table footnotes (CLI and HTML report).
COLUMN_NOTES = {
    "video": [
        "held-out MSE@h: mean squared error (0-255 scale) over the first h forecast frames; "
        "PSNR in dB; SSIM mean over frames; valid: leading frames with RMSE below 0.5 of the truth's temporal std",
        "long std: range over windows of the temporal std relative to the source (1 = as lively); "
        "drift: largest windowed mean shift in source temporal sigmas; sat%: extra share of pixels at 0/255; "
        "seam±: relative change of the gradient across patch borders (0 = no grid); jumps: frame-to-frame "
        "changes larger than any in the source; copy%: frames that are near-copies of a source frame; "
        "spec×/hist×: spectrum/histogram distance over the source-halves distance (1 = as close as the "
        "source is to itself)",
        "long appearance: grain = mean spatial gradient of the synthesized frames over the source's (1 = as "
        "sharp; wanted 0.9-1.1), grain1-5 = the one of the first 5 synthesized frames farthest from 1; seam× = "
        "worst column or row of the gradient profile over the median one, relative to the source (1 = no line "
        "stands out; wanted <= 1.2); struct = median SSIM of a synthesized frame to its most similar source "
        "frame over the same for source frames (|dt| > 2; wanted >= 0.9); colour% = synthesized pixels in "
        "CIELAB chroma bins the source never uses (wanted <= 0.5)",
        "in-sample MSE: synthesized from an early training frame against the source (the paper's Tables 1-2); "
        "copying the input scores 0",
    ],
    "mocap": [
        "held-out ang@h: mean absolute joint-angle error (degrees, moving bone channels) over the first h "
        "frames (120 fps: 60 = 0.5 s); pos@h: mean root-relative joint-position error (cm); valid: leading "
        "frames with joint-position RMSE below 0.5 of the truth's spread",
        "long gait%: worst relative error of the stride period (whole continuation and per window); std: range "
        "of per-channel windowed std over the source's; speed%: worst windowed forward-speed error; jump×/skate×: "
        "largest joint jump / foot skating over the source's; copy%: near-copies of source poses; spec×: "
        "spectrum distance over the source-halves distance",
        "in-sample ang/pos: from an early training frame against the source; copying the input scores 0",
    ],
    "series": [
        "held-out NRMSE@h: RMSE over the first h steps / the held-out truth's std (1 = no better than its mean); "
        "valid: leading steps with error below 0.5 of that std",
        "long: as for videos with each channel's source range mapped to 0..255 (sat% = values at or beyond the "
        "source's extremes)",
        "in-sample NRMSE: from an early training step against the source; copying the input scores 0",
    ],
}


def table(summary: dict) -> tuple[list[tuple[str, str]], list[list[str]]]:
    """Columns ``[(group, header)]`` and rows (method first) of the one-table summary."""
    kind = summary["kind"]
    cols = _columns(kind)
    rows = []
    for name in summary["methods"]:
        e = {sec: summary[sec].get(name) for sec in ("heldout", "long", "in_sample")}
        rows.append([name] + [get(e) for _, _, get in cols])
    return [("", "method")] + [(g, hd) for g, hd, _ in cols], rows


def format_table(summary: dict) -> str:
    """The table as aligned plain text (group names over their columns)."""
    cols, rows = table(summary)
    widths = [max(len(hd), *(len(r[i]) for r in rows)) for i, (_, hd) in enumerate(cols)]
    groups = []
    i = 0
    while i < len(cols):
        g = cols[i][0]
        j = i
        while j < len(cols) and cols[j][0] == g:
            j += 1
        span = sum(widths[i:j]) + 2 * (j - i - 1)
        groups.append(g.center(span, "-") if g else " " * span)
        i = j
    out = ["  ".join(groups).rstrip()]
    out.append("  ".join(hd.rjust(widths[k]) if k else hd.ljust(widths[k]) for k, (_, hd) in enumerate(cols)))
    for r in rows:
        out.append("  ".join(v.rjust(widths[k]) if k else v.ljust(widths[k]) for k, v in enumerate(r)))
    return "\n".join(out)
