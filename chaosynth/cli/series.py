"""``chaosynth series``: forecast a multivariate series jointly.

Reads, calls :func:`chaosynth.forecast.forecast_series`, writes, prints.
"""

from __future__ import annotations

import time
from typing import Any

import click
import numpy as np

from chaosynth import presets
from chaosynth.cli.common import (
    load_for_model,
    resolve_select,
    select_option,
    selection_line,
    tune_kh_option,
)
from chaosynth.cli.options import (
    emit_json,
    force_option,
    info,
    json_option,
    model_options,
    predict_params,
    quiet_option,
)
from chaosynth.errors import InputError
from chaosynth.forecast import forecast_series
from chaosynth.io.atomic import check_output
from chaosynth.io.series import write_series

#: The series command's own model defaults (also used by ``analyze`` for its skill selection);
#: they live in :data:`chaosynth.presets.SERIES_MODEL`.
SERIES_MODEL = presets.SERIES_MODEL


def _given(name: str) -> bool:
    ctx = click.get_current_context(silent=True)
    # given on the command line, by the environment or by a --config file
    return ctx is not None and ctx.get_parameter_source(name) not in (None, click.core.ParameterSource.DEFAULT)


@click.command("series")
@click.argument("input", type=click.Path(dir_okay=False))
@click.option("--steps", "-n", type=click.IntRange(min=1), required=True, help="New samples to forecast.")
@click.option(
    "-o", "--output", type=click.Path(dir_okay=False), required=True, help="CSV or NPY: input rows, then the new rows."
)
@model_options(**presets.command_defaults("series"))
@select_option
@tune_kh_option
@quiet_option
@force_option
@json_option
def command(
    input: str,
    steps: int,
    output: str,
    select: str | None,
    tune_kh: bool,
    quiet: bool,
    force: bool,
    as_json: bool,
    **kw: Any,
) -> None:
    """Forecast STEPS new samples of every channel of INPUT jointly.

    INPUT is CSV (header optional, one column per channel), NPY, or whitespace
    text.  The multivariate embedding is used unless --univariate.
    """
    t0 = time.perf_counter()
    params = predict_params(kw)
    out = check_output(output, force=force, inputs=[input])
    if out.suffix.lower() not in (".csv", ".npy", ".txt"):
        raise InputError(f"output {out}: use a .csv, .npy or .txt extension")
    s, constant = load_for_model(input)
    select = resolve_select(
        select,
        fixed=params.lags is not None or params.dims is not None,
        n_samples=s.values.shape[0],
        kernel=params.method == "kernel",
    )
    from chaosynth.resources import check_motion_memory

    check_motion_memory(
        s.values.shape[0], s.values.shape[1], steps, option=f"--steps {steps}", auto=params.auto, unit="rows"
    )
    for name in constant:
        info(f"note: channel {name} is constant; it is carried unchanged", quiet)
    if select == "skill" and params.method != "kernel":
        raise InputError(f"--select skill needs --method kernel (got {params.method})")
    if select == "skill" and (params.lags is not None or params.dims is not None):
        raise InputError("--select skill chooses the lag and dimension: do not also give --lag or --dim")
    tune_kh = tune_kh and not (_given("neighbours") or _given("bandwidth"))
    result = forecast_series(
        s.values, steps, params=params, select=select, tune_kh=tune_kh, names=s.names, on_stage=lambda m: info(m, quiet)
    )
    write_series(out, np.vstack([s.values, result.values]), s.names, header=s.has_header)
    head = {k: result.summary[k] for k in ("rows_in", "steps", "method")}
    summary = {
        "input": str(input),
        "output": str(out),
        **head,
        "seconds": round(time.perf_counter() - t0, 3),
        **{k: v for k, v in result.summary.items() if k not in head},
    }
    fitted = result.fitted
    if fitted.selection is not None:
        info(selection_line(fitted.selection), quiet)
    if "span_capped_channels" in summary:
        info(
            f"note: embedding span capped at {fitted.cap.max_span} samples for {fitted.cap.n_capped} channel(s) "
            "(input is short)",
            quiet,
        )
    if as_json:
        emit_json(summary)
    else:
        info(f"wrote {out} ({s.values.shape[0]} input + {steps} forecast rows) in {summary['seconds']} s", quiet)
