"""Evaluation of a plain multivariate series ``(T, C)``: the three protocols on the model itself.

Every forecast is the method's :class:`~chaosynth.predict.Predictor`
(``params.build().fit(...).forecast(...)``).  The protocols themselves are
:func:`chaosynth.evaluation.protocol.run_protocols`.
"""

from __future__ import annotations

import math
from typing import Mapping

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
from chaosynth.metrics._common import _ratio
from chaosynth.params import PredictParams

__all__ = ["HORIZONS", "MIN_TRAIN", "evaluate_series"]

#: Held-out horizons in steps ("all" = the whole remainder).
HORIZONS = (1, 5, 10, 25, 50, 100, "all")
#: Fewest training steps (the embedding needs a few cycles).
MIN_TRAIN = 16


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

    Examples
    --------
    A sine of period 20: the ``last`` baseline is right for one sample, the kernel
    model for the whole held-out part.

    >>> import numpy as np
    >>> from chaosynth.evaluation import evaluate_series
    >>> from chaosynth.params import PredictParams
    >>> methods = {"last": PredictParams(method="last"), "kernel": PredictParams()}
    >>> wave = np.sin(2 * np.pi * np.arange(160) / 20.0)[:, None]
    >>> ev = evaluate_series(wave, methods)
    >>> ev.summary["train_frames"], ev.summary["test_frames"]
    (107, 53)
    >>> [ev.summary["heldout"][m]["valid_time"] for m in ("last", "kernel")]
    [1, 53]
    """
    x = np.asarray(values, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2:
        raise ParameterError(f"values: expected shape (T, C), got {x.shape}")
    pl = plan(
        "series", len(x), methods, train_fraction=train_fraction, length=length, horizons=HORIZONS, min_train=MIN_TRAIN
    )
    t, n_train, n_long, s0, horizons, summary = pl.n_frames, pl.n_train, pl.n_long, pl.s0, pl.horizons, pl.summary
    summary["channels"] = int(x.shape[1])
    truth = x[n_train:]
    lo = x.min(axis=0)
    span = np.where(np.ptp(x, axis=0) > 0, np.ptp(x, axis=0), 1.0)

    def forecast(train, steps, p, stage, **kw):
        if stage:
            stage(0, 1)
        return p.build().fit(train).forecast(steps, **kw)

    def heldout(p, stage):
        pred = forecast(x[:n_train], t - n_train, p, stage, start=n_train - 1)
        entry = horizon_entry(M.horizon_errors(truth, pred, horizons, with_ssim=False), horizons, ("mse", "nrmse"))
        entry["valid_time"] = M.valid_prediction_time(truth, pred, VALID_THRESHOLD)
        return entry, pred, M.per_frame_errors(truth, pred, with_ssim=False)

    def long(p, stage):
        new = forecast(x, n_long - t, p, stage)
        full = np.concatenate([x, new], axis=0)
        rep = M.texture_report(_as_grey_levels(x, lo, span), _as_grey_levels(full, lo, span), n_source=t)
        return rep, new

    def in_sample(p, stage):
        pred = forecast(x, t - s0 - 1, p, stage, start=s0)
        ref = x[s0 + 1 :]
        m = M.mse(ref, pred)
        sigma = float(np.sqrt(x.var(axis=0).mean()))
        return {"mse": m, "nrmse": _ratio(math.sqrt(m), sigma)}, pred

    ev = Evaluation("series", summary, x, truth)
    return run_protocols(
        ev,
        pl.methods,
        heldout=heldout,
        long=long,
        in_sample=in_sample,
        on_progress=on_progress,
        keep_outputs=keep_outputs,
    )
