"""Compare forecasting methods on one input, three ways: the names of :mod:`chaosynth.evaluation`.

The code lives in the package :mod:`chaosynth.evaluation` (``protocol``, ``video``,
``motion``, ``series``, ``table``); this module keeps every name importable from
``chaosynth.evaluate``.
"""

from __future__ import annotations

from chaosynth.evaluation import (
    APPEARANCE_MIN_SIDE,
    COLUMN_NOTES,
    DEFAULT_LENGTH,
    DEFAULT_TRAIN_FRACTION,
    HORIZONS,
    MIN_TRAIN,
    VALID_THRESHOLD,
    Evaluation,
    Progress,
    check_fraction,
    check_length,
    evaluate_motion,
    evaluate_series,
    evaluate_video,
    format_table,
    in_sample_start,
    prepare_frames,
    split_point,
    table,
)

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
]
