"""Evaluation of a dynamic-texture clip: the three protocols through the texture pipeline.

Every method is :func:`chaosynth.texture.pipeline.synthesize_texture` with
its settings (the kernel model per patch, baselines on whole frames).
Held-out: MSE on the 0-255 scale, PSNR, SSIM, NRMSE by horizon and the valid
prediction time; long: :func:`chaosynth.metrics.texture_report` (seams on
the kernel model's patch grid) and :func:`chaosynth.metrics.appearance_report`;
in-sample: MSE and PSNR.  The protocols themselves are
:func:`chaosynth.evaluation.protocol.run_protocols`.
"""

from __future__ import annotations

import concurrent.futures as cf
from collections.abc import Mapping, Sequence

import numpy as np

from chaosynth import metrics as M
from chaosynth.errors import ParameterError
from chaosynth.evaluation.protocol import (
    DEFAULT_LENGTH,
    DEFAULT_TRAIN_FRACTION,
    VALID_THRESHOLD,
    Evaluation,
    Progress,
    horizon_entry,
    plan,
    run_protocols,
)
from chaosynth.metrics.agreement import _psnr_from_mse
from chaosynth.params import PredictParams
from chaosynth.pixels import to_uint8
from chaosynth.presets import KERNEL_OVERLAP, KERNEL_PATCH, TEXTURE_MIN_FRAMES

__all__ = ["APPEARANCE_MIN_SIDE", "HORIZONS", "MIN_TRAIN", "evaluate_video", "prepare_frames"]

#: Held-out horizons in frames ("all" = the whole remainder).
HORIZONS = (1, 5, 10, 25, "all")
#: Fewest training frames (the embedding needs a few cycles).
MIN_TRAIN = TEXTURE_MIN_FRAMES
#: Smallest frame side with appearance figures (SSIM's 7x7 window).
APPEARANCE_MIN_SIDE = 7


def prepare_frames(
    frames: np.ndarray,
    *,
    crop: Sequence[int] | None = None,
    downscale: int = 1,
    max_frames: int | None = None,
    gray: bool = False,
) -> tuple[np.ndarray, list[str]]:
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
            raise ParameterError(f"crop {r},{col},{hh},{ww}: the window must lie inside the {h}x{w} (HxW) frame")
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
    executor: cf.Executor | None = None,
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

    Examples
    --------
    A grey wave travelling across 16x16 frames, the ``last`` baseline only:

    >>> import numpy as np
    >>> from chaosynth.evaluation import evaluate_video
    >>> from chaosynth.params import PredictParams
    >>> t = np.arange(40)[:, None, None, None]
    >>> x = np.arange(16)[None, None, :, None]
    >>> clip = (127 + 100 * np.sin(2 * np.pi * (x - 2 * t) / 16)).astype(np.uint8).repeat(16, axis=1)
    >>> ev = evaluate_video(clip, {"last": PredictParams(method="last")})
    >>> sorted(ev.summary["heldout"]["last"])
    ['mse', 'nrmse', 'psnr', 'seconds', 'ssim', 'valid_time']
    """
    from chaosynth.texture.patches import PatchGrid
    from chaosynth.texture.pipeline import synthesize_texture

    if frames.ndim != 4 or frames.dtype != np.uint8:
        raise ParameterError(f"frames: expected uint8 (T, H, W, C), got {frames.dtype} {frames.shape}")
    pl = plan(
        "video",
        len(frames),
        methods,
        train_fraction=train_fraction,
        length=length,
        horizons=HORIZONS,
        min_train=MIN_TRAIN,
    )
    t, h, w, c = frames.shape
    n_train, n_long, s0, horizons, summary = pl.n_train, pl.n_long, pl.s0, pl.horizons, pl.summary
    summary["size"] = [int(h), int(w), int(c)]
    # the kernel model's grid (coherent output moves its grid every frame: no fixed border lines)
    kp = KERNEL_PATCH if patch is None else int(patch)
    ko = KERNEL_OVERLAP if overlap is None else int(overlap)
    summary["patch"], summary["overlap"] = kp, ko
    borders = PatchGrid(h, w, patch=kp, overlap=ko).border_lines()
    has_borders = bool(borders[0] or borders[1])
    truth = frames[n_train:]

    def synth(source, n_new, p, stage, **kw):
        new, _ = synthesize_texture(
            source, n_new, params=p, patch=patch, overlap=overlap, executor=executor, on_progress=stage, **kw
        )
        return new

    def heldout(p, stage):
        new = synth(frames[:n_train], t - n_train, p, stage)
        entry = horizon_entry(M.horizon_errors(truth, new, horizons), horizons, ("mse", "psnr", "ssim", "nrmse"))
        entry["valid_time"] = M.valid_prediction_time(truth, new, VALID_THRESHOLD)
        return entry, new, M.per_frame_errors(truth, new)

    def long(p, stage):
        new = synth(frames, n_long - t, p, stage)
        full = np.concatenate([frames, new], axis=0)
        rep = M.texture_report(frames, full, n_source=t, patch_borders=borders if has_borders else None)
        if min(h, w) >= APPEARANCE_MIN_SIDE:
            rep.update(M.appearance_report(frames, new))
        return rep, new

    def in_sample(p, stage):
        new = synth(frames, t - s0 - 1, p, stage, start=s0)
        m = M.mse(frames[s0 + 1 :], new)
        return {"mse": m, "psnr": _psnr_from_mse(m, 255.0)}, new

    ev = Evaluation("video", summary, frames, truth)
    return run_protocols(
        ev,
        pl.methods,
        heldout=heldout,
        long=long,
        in_sample=in_sample,
        on_progress=on_progress,
        keep_outputs=keep_outputs,
    )
