"""Options shared by several commands, and small CLI helpers."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar, overload

import click

from chaosynth import presets
from chaosynth.errors import ParameterError

if TYPE_CHECKING:
    from click._termui_impl import ProgressBar

    from chaosynth.params import PredictParams

F = TypeVar("F", bound=Callable[..., Any])


def int_list(value: str | None, name: str) -> tuple[int, ...] | None:
    """``"3"`` or ``"3,4,5"`` -> tuple of ints (None passes through)."""
    if value is None:
        return None
    try:
        out = tuple(int(v) for v in str(value).split(",") if v.strip())
    except ValueError:
        raise ParameterError(f"{name}: expected an integer or a comma list of integers, got {value!r}") from None
    if not out or min(out) < 1:
        raise ParameterError(f"{name}: values must be integers >= 1, got {value!r}")
    return out


class FiniteFloat(click.FloatRange):
    """A float option that refuses ``nan`` and ``inf`` (and, like FloatRange, values out of range) at parsing."""

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        """Parse ``value`` as a float; fail on ``nan``/``inf``, then apply the range check."""
        rv = click.FLOAT.convert(value, param, ctx)
        if not math.isfinite(rv):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        return super().convert(rv, param, ctx)


MAX_FPS = 1000.0  # frame rates above this are not a video's (and 1e30 overflows the containers' time bases)
FPS = FiniteFloat(min=0, min_open=True, max=MAX_FPS)
MAX_FRAMES_FACTOR = 10000.0  # batch --frames-factor: a 10 s clip becomes 28 hours


def _cap_jobs(_ctx, _param, value):
    """--jobs above the core count is capped (more processes than cores only add overhead)."""
    if value is None:
        return None
    from chaosynth.parallel import default_jobs

    n = default_jobs()
    if value > n:
        click.echo(f"note: --jobs {value} is more than the {n} core(s) here; using {n}", err=True)
        return n
    return value


def jobs_option(help_text: str = "Worker processes (default: all cores; at most the core count).") -> Callable[[F], F]:
    """``--jobs/-j``, capped at the number of cores with a note on stderr."""
    return click.option("--jobs", "-j", type=click.IntRange(min=1), default=None, callback=_cap_jobs, help=help_text)


quiet_option = click.option("-q", "--quiet", is_flag=True, help="No progress or summary on stderr.")
force_option = click.option("--force", is_flag=True, help="Overwrite an existing output.")
json_option = click.option("--json", "as_json", is_flag=True, help="Print exactly one JSON object on stdout.")


#: The paper's model settings every command starts from (:data:`chaosynth.presets.MODEL_DEFAULTS`).
MODEL_DEFAULTS = presets.MODEL_DEFAULTS


def texture_grid_options(f: F) -> F:
    """Patch grid, workers and colour options shared by ``texture`` and ``batch``."""
    opts = [
        click.option(
            "--patch",
            type=click.IntRange(min=2),
            default=None,
            help="Patch size in pixels (default: from the clip's spatial correlation length for "
            "--method coherent, strips of the frame's height 1.25 times as wide on flames; 25 for kernel).",
        ),
        click.option(
            "--overlap",
            type=click.IntRange(min=0),
            default=None,
            help="Overlap of neighbouring patches (default: 3/8 of the patch for coherent, 5/12 of a "
            "strip; 10 for kernel; 0 = the paper's tiling).",
        ),
        jobs_option(),
        click.option(
            "--scheduler", default=None, help="dask.distributed scheduler address, or 'local' for a LocalCluster."
        ),
        click.option("--gray", is_flag=True, help="Convert colour input to grey."),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


@overload
def model_options(f: None = None, /, **defaults: Any) -> Callable[[F], F]: ...
@overload
def model_options(f: F, /, **defaults: Any) -> F: ...
def model_options(f: F | None = None, /, **defaults: Any) -> F | Callable[[F], F]:
    """Options of the forecasting model, shared by series, texture, mocap and evaluate.

    Use as ``@model_options`` or ``@model_options(**presets.command_defaults("texture"))``
    to give a command its own (measured) defaults; the rest are
    :data:`chaosynth.presets.MODEL_OPTIONS`.
    """
    d = {**presets.MODEL_OPTIONS, **defaults}

    def deco(fn: F) -> F:
        opts = [
            click.option(
                "--method",
                default=d["method"],
                show_default=True,
                help="texture: coherent (patches show source moments chosen by the chaotic model; the "
                "default) or kernel (the paper's per-patch forecast); or a baseline: lds, lds-stable, "
                "lds-noisefree, pca-ar, loop, last, video-texture.",
            ),
            click.option(
                "--neighbours",
                "-k",
                type=click.IntRange(min=1),
                default=d["neighbours"],
                show_default=True,
                help="N_n, neighbours per prediction.",
            ),
            click.option(
                "--bandwidth",
                "bandwidth",
                type=FiniteFloat(min=0, min_open=True),
                default=d["bandwidth"],
                show_default=True,
                help="Kernel bandwidth in units of the attractor's nearest-neighbour spacing (paper: 0.5).",
            ),
            click.option(
                "--kernel", type=click.Choice(["gaussian", "epanechnikov"]), default=d["kernel"], show_default=True
            ),
            click.option(
                "--univariate",
                is_flag=True,
                default=d["univariate"],
                help="Embed each channel alone (the paper's comparison).",
            ),
            click.option(
                "--lag",
                default=d["lag"],
                help="Delay: one value or a comma list per channel (default: mutual information).",
            ),
            click.option(
                "--dim",
                default=d["dim"],
                help="Dimension: one value or a comma list (default: false nearest neighbours).",
            ),
            click.option("--dim-method", type=click.Choice(["fnn", "cao"]), default=d["dim_method"], show_default=True),
            click.option(
                "--pull",
                type=FiniteFloat(0, 1),
                default=d["pull"],
                show_default=True,
                help="1 = paper update z+sum w(y'-y); <1 draws the state back onto the attractor.",
            ),
            click.option(
                "--local-linear/--no-local-linear",
                default=d["local_linear"],
                show_default=True,
                help="Local linear correction of the kernel average (beyond the paper).",
            ),
            click.option(
                "--consistent/--free-rows",
                "consistent",
                default=d["consistent"],
                show_default=True,
                help="Rebuild each predicted row from known samples (consistent delays), or iterate the "
                "full predicted row as the paper does.",
            ),
            click.option(
                "--auto",
                is_flag=True,
                default=d["auto"],
                help="Choose neighbours and bandwidth by leave-one-out one-step error.",
            ),
            click.option(
                "--seed", type=int, default=d["seed"], show_default=True, help="Seed of stochastic baselines."
            ),
        ]
        for opt in reversed(opts):
            fn = opt(fn)
        return fn

    return deco(f) if f is not None else deco


def predict_params(kw: dict[str, Any], **extra: Any) -> PredictParams:
    """Build :class:`PredictParams` from the parsed model options (removing them from ``kw``)."""
    from chaosynth.params import PredictParams

    fields = dict(
        method=kw.pop("method"),
        neighbours=kw.pop("neighbours"),
        bandwidth=kw.pop("bandwidth"),
        kernel=kw.pop("kernel"),
        univariate=kw.pop("univariate"),
        lags=int_list(kw.pop("lag"), "--lag"),
        dims=int_list(kw.pop("dim"), "--dim"),
        dim_method=kw.pop("dim_method"),
        pull=kw.pop("pull"),
        local_linear=kw.pop("local_linear"),
        consistent=kw.pop("consistent"),
        auto=kw.pop("auto"),
        seed=kw.pop("seed"),
    )
    fields.update(extra)
    return PredictParams(**fields)


def emit_json(obj: Any) -> None:
    """Write one strict JSON object on stdout (NaN and infinities as null)."""
    from chaosynth.jsonsafe import jsonable

    click.echo(json.dumps(jsonable(obj), indent=None, sort_keys=False, allow_nan=False, default=str))


def info(msg: str, quiet: bool) -> None:
    """Print ``msg`` on stderr unless ``quiet``."""
    if not quiet:
        click.echo(msg, err=True)


def info_notes(notes: tuple[str, ...], quiet: bool) -> None:
    """Print what the reader noted about an input (``Clip.notes``), a ``note:`` line each, unless ``quiet``."""
    for line in notes:
        info(f"note: {line}", quiet)


class Progress:
    """A stderr progress bar fed through ``on_progress(done, total)`` callbacks."""

    def __init__(self, label: str, quiet: bool):
        self.label, self.quiet = label, quiet
        self._bar: ProgressBar[int] | None = None
        self._done = 0

    def __call__(self, done: int, total: int) -> None:
        """Advance the bar to ``done`` of ``total`` (created at the first call; nothing if quiet)."""
        if self.quiet:
            return
        if self._bar is None:
            self._bar = click.progressbar(length=total, label=self.label, file=sys.stderr)
            self._bar.__enter__()
        self._bar.update(done - self._done)
        self._done = done

    def close(self) -> None:
        """Finish and remove the bar, if one was shown."""
        if self._bar is not None:
            self._bar.__exit__(None, None, None)
            self._bar = None
