"""The three-protocol driver shared by every kind of input (pure: arrays in, figures out).

One split for every method, then three protocols per method:

held-out continuation
    Train on the first :func:`split_point` frames (``round(train_fraction * T)``),
    roll out from the last training state, compare with the true rest.
long synthesis
    Train on the whole input and synthesize ``n_long`` frames (``length`` times
    the input); no truth, so the continuation is compared with the source.
in-sample (the paper's Tables 1-2)
    Train on the whole input, synthesize from :func:`in_sample_start` and
    compare with the source frames that follow (copying scores 0).

A kind of input (:mod:`~chaosynth.evaluation.video`, :mod:`~.motion`,
:mod:`~.series`) supplies three functions of ``(params, stage)`` -- what one
protocol does for one method -- and :func:`run_protocols` runs them for every
method, times them, records a :class:`~chaosynth.errors.ChaosynthError` as the
method's error instead of raising it, and keeps the outputs when asked.

The held-out rule (:func:`split_point`) is the one of every held-out figure
of the project: :func:`chaosynth.mocap.quality.held_out_errors` calls it too.
"""

from __future__ import annotations

import inspect
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from functools import partial
from typing import Any

import numpy as np

from chaosynth.errors import ChaosynthError, ParameterError
from chaosynth.jsonsafe import jsonable
from chaosynth.params import PredictParams
from chaosynth.presets import EVAL_LENGTH, EVAL_TRAIN_FRACTION

__all__ = [
    "DEFAULT_LENGTH",
    "DEFAULT_TRAIN_FRACTION",
    "Evaluation",
    "Plan",
    "Progress",
    "VALID_THRESHOLD",
    "check_fraction",
    "check_length",
    "check_methods",
    "cumulative",
    "horizon_entry",
    "in_sample_start",
    "plan",
    "run_protocols",
    "split_point",
]

#: Held-out split and long-synthesis length (their home is :mod:`chaosynth.presets`).
DEFAULT_TRAIN_FRACTION = EVAL_TRAIN_FRACTION
DEFAULT_LENGTH = EVAL_LENGTH
#: Valid prediction time: leading frames whose error stays below this share of the truth's spread.
VALID_THRESHOLD = 0.5

#: ``on_progress(stage_label, done, total)``.
Progress = Callable[[str, int, int], None]
#: ``stage(done, total)``: progress of one protocol of one method.
Stage = Callable[[int, int], None]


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


def check_fraction(train_fraction: Any) -> float:
    """The train fraction as a float strictly between 0 and 1 (else ParameterError)."""
    try:
        f = float(train_fraction)
    except (TypeError, ValueError):
        raise ParameterError(f"train fraction: expected a number in (0, 1), got {train_fraction!r}") from None
    if not (math.isfinite(f) and 0.0 < f < 1.0):
        raise ParameterError(f"train fraction: must be strictly between 0 and 1, got {train_fraction!r}")
    return f


def split_point(n_frames: int, train_fraction: float = DEFAULT_TRAIN_FRACTION, *, min_train: int = 12) -> int:
    """Training frames of the held-out split: ``round(train_fraction * T)``.

    The one held-out rule of chaosynth (``evaluate`` for every kind of input,
    and :func:`chaosynth.mocap.quality.held_out_errors`).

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


def check_methods(methods: Mapping[str, PredictParams]) -> dict[str, PredictParams]:
    """``{label: PredictParams}`` checked (at least one; every value a PredictParams)."""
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


def cumulative(per_frame: np.ndarray, horizons: Sequence[int | str]) -> dict:
    """Mean of a per-frame error over the first h frames, per horizon (None beyond the data)."""
    n = len(per_frame)
    out = {}
    for h in horizons:
        m = n if h == "all" else int(h)
        out[_key(h)] = float(np.mean(per_frame[:m])) if m <= n else None
    return out


def horizon_entry(
    table: Mapping[int | str, Mapping[str, float]], horizons: Sequence[int | str], figures: Sequence[str]
) -> dict:
    """``{figure: {horizon: value}}`` from :func:`chaosynth.metrics.horizon_errors` (None beyond the data)."""
    return {fig: {_key(hz): (table[hz][fig] if hz in table else None) for hz in horizons} for fig in figures}


@dataclass
class Evaluation:
    """What :func:`evaluate_video` / :func:`evaluate_motion` / :func:`evaluate_series` return.

    Attributes
    ----------
    kind : {"video", "mocap", "series"}
    summary : dict
        JSON-ready figures (see :mod:`chaosynth.evaluation`).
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
    return jsonable(d)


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


@dataclass(frozen=True)
class Plan:
    """The split of one evaluation: what every method of every kind is run on.

    Attributes
    ----------
    methods : dict of str to PredictParams
        Checked, in table order.
    n_frames, n_train, n_long, s0 : int
        Input length, held-out training frames, long output length, in-sample start.
    horizons : tuple
        Held-out horizons in frames (``"all"`` = the remainder).
    summary : dict
        The JSON summary, filled in by :func:`run_protocols`.
    """

    methods: dict
    n_frames: int
    n_train: int
    n_long: int
    s0: int
    horizons: tuple
    summary: dict


def plan(
    kind: str,
    n_frames: int,
    methods: Mapping[str, PredictParams],
    *,
    train_fraction: float,
    length: float,
    horizons: Sequence[int | str],
    min_train: int,
    long_margin: int = 2,
) -> Plan:
    """Check the methods, the split and the length; the summary skeleton.

    Parameters
    ----------
    kind : str
        ``summary["kind"]``.
    n_frames : int
    methods : mapping of str to PredictParams
    train_fraction : float
        Held-out split (:func:`split_point`).
    length : float
        Long output as a multiple of ``n_frames`` (:func:`check_length`).
    horizons : sequence
    min_train : int
        Fewest training frames of the held-out split.
    long_margin : int
        The long output has at least ``n_frames + long_margin`` frames.

    Returns
    -------
    Plan
    """
    methods = check_methods(methods)
    t = int(n_frames)
    n_train = split_point(t, train_fraction, min_train=min_train)
    length = check_length(length)
    n_long = max(t + int(long_margin), int(round(length * t)))
    s0 = in_sample_start(t)
    horizons = tuple(horizons)
    summary = _base_summary(kind, t, n_train, n_long, s0, methods, train_fraction, horizons)
    return Plan(methods, t, n_train, n_long, s0, horizons, summary)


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
    summary[section][name] = jsonable(entry)
    return arr


def _stage(on_progress: Progress | None, label: str) -> Stage | None:
    if on_progress is None:
        return None
    return lambda done, total: on_progress(label, done, total)


def _with_curves(ev: Evaluation, name: str, res: tuple) -> tuple:
    entry, pred, curves = res
    ev.curves[name] = curves
    return entry, pred


#: (summary section = Evaluation attribute, progress label) of the three protocols, in run order.
SECTIONS = (("heldout", "held-out"), ("long", "long"), ("in_sample", "in-sample"))


def run_protocols(
    ev: Evaluation,
    methods: Mapping[str, PredictParams],
    *,
    heldout: Callable[[PredictParams, Stage | None], tuple[dict, np.ndarray, dict]],
    long: Callable[[PredictParams, Stage | None], tuple[dict, np.ndarray]],
    in_sample: Callable[[PredictParams, Stage | None], tuple[dict, np.ndarray]],
    on_progress: Progress | None = None,
    keep_outputs: bool = False,
) -> Evaluation:
    """Run held-out, long and in-sample for every method, in that order, into ``ev``.

    Parameters
    ----------
    ev : Evaluation
        Its ``summary`` (from :func:`plan`) receives ``heldout``/``long``/
        ``in_sample`` entries per method (``None`` and an ``errors`` entry
        when the protocol raised a ChaosynthError), each with ``seconds``.
    methods : mapping of str to PredictParams
    heldout : callable
        ``heldout(params, stage) -> (entry, forecast, curves)``: the figures,
        the forecast frames and the per-frame error curves (``ev.curves``).
    long, in_sample : callable
        ``fn(params, stage) -> (entry, frames)``.
    on_progress : callable, optional
        ``on_progress(label, done, total)``; ``stage`` is it bound to the
        label ``"held-out NAME"``, ``"long NAME"`` or ``"in-sample NAME"``
        (None without ``on_progress``).
    keep_outputs : bool
        Keep the frames in ``ev.heldout`` / ``ev.long`` / ``ev.in_sample``.

    Returns
    -------
    Evaluation
        ``ev``.
    """
    protocols = {
        "heldout": lambda p, stage, name: _with_curves(ev, name, heldout(p, stage)),
        "long": lambda p, stage, name: long(p, stage),
        "in_sample": lambda p, stage, name: in_sample(p, stage),
    }
    for name, p in methods.items():
        for section, label in SECTIONS:
            call = partial(protocols[section], p, _stage(on_progress, f"{label} {name}"), name)
            out = _run(ev.summary, section, name, call)
            if keep_outputs and out is not None:
                getattr(ev, section)[name] = out
    return ev
