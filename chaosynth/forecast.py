"""What ``chaosynth series`` computes (pure: arrays in, the forecast and its summary out).

:func:`forecast_series` chooses the lag and dimension of every channel (by
mutual information + false nearest neighbours, or by held-out forecast skill),
fits one model to the whole series and forecasts new samples of every channel
jointly.  The command (:mod:`chaosynth.cli.series`) reads the file, calls it,
writes the input rows followed by the new ones and prints the summary.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from chaosynth.errors import ParameterError
from chaosynth.params import PredictParams
from chaosynth.predict.base import ModelSummary

__all__ = ["SeriesForecast", "default_select", "forecast_series"]


@dataclass(frozen=True)
class SeriesForecast:
    """What :func:`forecast_series` returns; unpacks as ``new_rows, summary``.

    Attributes
    ----------
    values : np.ndarray [shape=(steps, C)]
        The new rows (the forecast only, not the input).
    summary : dict
        JSON-ready: ``rows_in``, ``steps``, ``method`` and, for a model with a
        delay embedding, ``channels`` (name, lag, dim), ``neighbours``,
        ``bandwidth``, ``select``, with the skill selection ``selection``, and
        ``span_capped_channels`` when a short input capped an embedding span.
    fitted : ModelSummary
        What the fitted model chose (its ``selection`` and ``cap`` say how).
    """

    values: np.ndarray
    summary: dict[str, Any]
    fitted: ModelSummary

    def __iter__(self) -> Iterator[Any]:
        return iter((self.values, self.summary))


def default_select(params: PredictParams, n_samples: int) -> str:
    """The lag/dimension selection when none is given.

    Skill, unless lags or dimensions are fixed, the model is a baseline or the
    series too short to hold a part out (then mi-fnn).
    """
    from chaosynth.embedding.skill import SERIES_SELECT, enough_samples

    fixed = params.lags is not None or params.dims is not None
    if fixed or params.method != "kernel" or not enough_samples(n_samples):
        return "mi-fnn"
    return SERIES_SELECT


def forecast_series(
    values: np.ndarray,
    steps: int,
    *,
    params: PredictParams | None = None,
    select: str | None = None,
    tune_kh: bool | None = None,
    names: Sequence[str] | None = None,
    on_stage: Callable[[str], None] | None = None,
) -> SeriesForecast:
    """Forecast ``steps`` new samples of every channel of ``values`` jointly.

    Parameters
    ----------
    values : np.ndarray [shape=(T, C)]
        The series, one column per channel.
    steps : int
        New samples to forecast (at least 1).
    params : PredictParams, optional
        The model; default :data:`chaosynth.presets.SERIES_PARAMS` (the
        ``series`` command's settings).
    select : {"mi-fnn", "skill"}, optional
        How the lag and dimension are chosen; default :func:`default_select`.
        ``"skill"`` needs the kernel model and no fixed lags or dimensions.
    tune_kh : bool, optional
        With ``select="skill"``: also choose the neighbours and the bandwidth by
        skill; default :data:`chaosynth.embedding.skill.SERIES_TUNE_KH`.
    names : sequence of str, optional
        Channel names for the summary; default ``x0, x1, ...``.
    on_stage : callable, optional
        Called with a one-line message before the skill selection (it takes
        seconds).

    Returns
    -------
    SeriesForecast
        The new rows ``(steps, C)`` and the JSON-ready summary (unpacks as
        ``new_rows, summary``).

    Raises
    ------
    ParameterError
        A bad ``steps``, ``select`` or ``names``, or ``select="skill"`` with a
        baseline or with fixed lags or dimensions.

    Examples
    --------
    >>> import numpy as np
    >>> from chaosynth.forecast import forecast_series
    >>> t = np.arange(200)
    >>> wave = np.stack([np.sin(2 * np.pi * t / 25), np.cos(2 * np.pi * t / 25)], axis=1)
    >>> new, summary = forecast_series(wave, 10, select="mi-fnn", names=["s", "c"])
    >>> new.shape
    (10, 2)
    >>> summary["rows_in"], summary["steps"], summary["select"], [c["name"] for c in summary["channels"]]
    (200, 10, 'mi-fnn', ['s', 'c'])
    >>> bool(np.abs(new - wave[:10]).max() < 0.1)  # a period is 25 samples: 200 + k is 0 + k
    True
    """
    from chaosynth import presets
    from chaosynth.embedding.skill import SELECT_METHODS, SERIES_TUNE_KH

    params = presets.SERIES_PARAMS if params is None else params
    values = np.asarray(values)
    if values.ndim != 2:
        raise ParameterError(f"values must be a 2-D array (T, C), got shape {values.shape}")
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise ParameterError(f"steps must be a positive integer, got {steps!r}")
    n_rows, n_channels = values.shape
    names = [f"x{i}" for i in range(n_channels)] if names is None else list(names)
    if len(names) != n_channels:
        raise ParameterError(f"{len(names)} name(s) for {n_channels} channel(s)")
    select = default_select(params, n_rows) if select is None else select
    if select not in SELECT_METHODS:
        raise ParameterError(f"select must be one of {', '.join(SELECT_METHODS)}, got {select!r}")
    if select == "skill" and params.method != "kernel":
        raise ParameterError(f"select='skill' needs the kernel model (got method {params.method!r})")
    if select == "skill" and (params.lags is not None or params.dims is not None):
        raise ParameterError("select='skill' chooses the lag and dimension: do not also fix lags or dims")
    tune_kh = SERIES_TUNE_KH if tune_kh is None else bool(tune_kh)

    if select == "skill":
        if on_stage is not None:
            on_stage("choosing lag and dimension by held-out forecast skill...")
        model = params.build(select="skill", select_options={"tune_kh": tune_kh}).fit(values)
    else:
        model = params.build().fit(values)
    new = model.forecast(steps)
    summary: dict[str, Any] = {"rows_in": int(n_rows), "steps": int(steps), "method": params.method}
    fitted = model.summary()
    est = fitted.estimate
    if est is not None:
        summary["channels"] = [{"name": n, "lag": int(l), "dim": int(d)} for n, l, d in zip(names, est.lags, est.dims)]
        summary["neighbours"] = fitted.neighbours
        summary["bandwidth"] = fitted.bandwidth
        summary["select"] = select
        if fitted.selection is not None:
            summary["selection"] = fitted.selection.summary()
        if fitted.cap is not None and fitted.cap.n_capped:
            summary["span_capped_channels"] = fitted.cap.n_capped
    return SeriesForecast(new, summary, fitted)
