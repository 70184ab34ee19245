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

Modules: :mod:`~chaosynth.evaluation.protocol` (the split and the one
three-protocol driver), :mod:`~.video`, :mod:`~.motion`, :mod:`~.series` (what
each protocol does for that kind of input), :mod:`~.table` (the one-table
summary).
"""

from __future__ import annotations

import importlib

#: Public name -> submodule; loaded on first use, so that ``chaosynth.evaluation.protocol`` (the split
#: that :mod:`chaosynth.mocap.quality` uses) imports neither the metrics nor the pipelines.
_EXPORTS = {
    **dict.fromkeys(("DEFAULT_LENGTH", "DEFAULT_TRAIN_FRACTION", "VALID_THRESHOLD", "Evaluation", "Progress",
                     "check_fraction", "check_length", "in_sample_start", "run_protocols", "split_point"),
                    "protocol"),
    **dict.fromkeys(("APPEARANCE_MIN_SIDE", "evaluate_video", "prepare_frames"), "video"),
    "evaluate_motion": "motion",
    "evaluate_series": "series",
}  # fmt: skip
_KINDS = {"video": "video", "mocap": "motion", "series": "series"}

# Bound now (table.py is light): the function ``table`` must win over the submodule of the same name.
from chaosynth.evaluation.table import COLUMN_NOTES, format_table, table  # noqa: E402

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
    "APPEARANCE_MIN_SIDE",
    "COLUMN_NOTES",
    "MIN_TRAIN",
    "Progress",
    "VALID_THRESHOLD",
    "run_protocols",
]


def __getattr__(name: str):
    if name in ("HORIZONS", "MIN_TRAIN"):
        # Held-out horizons in frames ("all" = the whole remainder) / fewest training frames, per kind of input.
        value = {kind: getattr(importlib.import_module(f"{__name__}.{mod}"), name) for kind, mod in _KINDS.items()}
    elif name in _EXPORTS:
        value = getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
