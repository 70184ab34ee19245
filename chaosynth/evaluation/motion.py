"""Evaluation of a motion-capture trial: the three protocols through the mocap pipeline.

Every forecast is :func:`chaosynth.mocap.pipeline.synthesize_motion` (what the
mocap command writes).  Held-out: joint-angle and root-relative joint-position
errors by horizon (:func:`chaosynth.mocap.quality.pose_errors`); long:
:func:`chaosynth.mocap.quality.long_synthesis_report` plus near-copies and the
spectrum ratio on the encoded channels; in-sample: mean angle and position
errors.  The protocols themselves are :func:`chaosynth.evaluation.protocol.run_protocols`.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from chaosynth import metrics as M
from chaosynth.errors import ParameterError
from chaosynth.evaluation.protocol import (
    DEFAULT_LENGTH,
    DEFAULT_TRAIN_FRACTION,
    VALID_THRESHOLD,
    Evaluation,
    Progress,
    cumulative,
    plan,
    run_protocols,
)
from chaosynth.metrics._common import _ratio
from chaosynth.params import PredictParams
from chaosynth.presets import MOCAP_FPS, MOCAP_MIN_FRAMES

if TYPE_CHECKING:
    from chaosynth.mocap.skeleton import Skeleton

__all__ = ["HORIZONS", "MIN_TRAIN", "evaluate_motion"]

#: Held-out horizons in frames ("all" = the whole remainder); 60 / 120 frames = 0.5 / 1 s at 120 fps.
HORIZONS = (1, 5, 10, 25, 60, 120, "all")
#: Fewest training frames (the embedding needs a few cycles).
MIN_TRAIN = MOCAP_MIN_FRAMES
#: The long output has at least this many frames more than the trial (the long-synthesis report needs 8).
LONG_MARGIN = 9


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
    skeleton: Skeleton,
    values: np.ndarray,
    methods: Mapping[str, PredictParams],
    *,
    fps: float = MOCAP_FPS,
    train_fraction: float = DEFAULT_TRAIN_FRACTION,
    length: float = DEFAULT_LENGTH,
    synth_options: Mapping[str, Any] | None = None,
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

    Examples
    --------
    From the repository root, which holds ``samples/``:

    >>> from chaosynth.evaluation import evaluate_motion
    >>> from chaosynth.mocap.formats.amc import read_amc
    >>> from chaosynth.mocap.formats.asf import read_asf
    >>> from chaosynth.params import PredictParams
    >>> skeleton = read_asf("samples/07.asf")
    >>> walk = read_amc("samples/07_01.amc", skeleton)
    >>> ev = evaluate_motion(skeleton, walk.values[:240], {"last": PredictParams(method="last")})
    >>> ev.kind, ev.summary["frames"]
    ('mocap', 240)
    """
    from chaosynth.mocap.motion import MotionEncoding
    from chaosynth.mocap.pipeline import synthesize_motion
    from chaosynth.mocap.quality import angle_channel_mask, long_synthesis_report, pose_errors

    v = np.asarray(values, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != skeleton.n_channels:
        raise ParameterError(f"values: expected shape (T, {skeleton.n_channels}), got {v.shape}")
    opts = dict(synth_options or {})
    if "fps" in inspect.signature(synthesize_motion).parameters:
        opts.setdefault("fps", float(fps))
    pl = plan(
        "mocap",
        len(v),
        methods,
        train_fraction=train_fraction,
        length=length,
        horizons=HORIZONS,
        min_train=MIN_TRAIN,
        long_margin=LONG_MARGIN,
    )
    t, n_train, n_long, s0, horizons, summary = pl.n_frames, pl.n_train, pl.n_long, pl.s0, pl.horizons, pl.summary
    summary["fps"] = float(fps)
    summary["channels"] = int(v.shape[1])
    truth = v[n_train:]
    channels = angle_channel_mask(skeleton, v)
    truth_rel = _root_relative(skeleton, truth)

    def synth(vals, n_total, p, stage, **kw):
        if stage:
            stage(0, 1)
        out, _ = synthesize_motion(vals, n_total, skeleton=skeleton, params=p, **{**opts, **kw})
        return out

    def heldout(p, stage):
        pred = synth(v[:n_train], t, p, stage)[n_train:]
        err = pose_errors(skeleton, truth, pred, channels=channels)
        entry: dict[str, Any] = {k: cumulative(e, horizons) for k, e in err.items()}
        entry["valid_time"] = M.valid_prediction_time(truth_rel, _root_relative(skeleton, pred), VALID_THRESHOLD)
        entry["valid_seconds"] = entry["valid_time"] / float(fps)
        return entry, pred, err

    def long(p, stage):
        out = synth(v, n_long, p, stage)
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
        rep["spectrum_ratio"] = _ratio(spec, spec_self)
        return rep, out[t:]

    def in_sample(p, stage):
        pred = synth(v, t, p, stage, start=s0)[s0 + 1 :]
        err = pose_errors(skeleton, v[s0 + 1 :], pred, channels=channels)
        return {k: float(e.mean()) for k, e in err.items()}, pred

    ev = Evaluation("mocap", summary, v, truth, skeleton=skeleton, fps=float(fps))
    return run_protocols(
        ev,
        pl.methods,
        heldout=heldout,
        long=long,
        in_sample=in_sample,
        on_progress=on_progress,
        keep_outputs=keep_outputs,
    )
