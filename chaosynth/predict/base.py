"""The predictor interface shared by the kernel model and every baseline.

A predictor is fitted on a multivariate series ``x [shape=(T, C)]`` (T time steps,
C channels: pixels of a frame or patch, body channels, ...) and forecasts new
samples that follow a chosen frame of that series.  Baselines and the kernel
model are interchangeable, so ``--method`` and ``evaluate`` need no special cases.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Protocol, TypeVar, runtime_checkable

import numpy as np

from chaosynth.errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from chaosynth.embedding.delay import CapReport, DelayLayout
    from chaosynth.embedding.estimate import EmbeddingEstimate


@dataclass(frozen=True, eq=False)
class ModelSummary:
    """What a fitted predictor chose, for the callers that report it (:meth:`Predictor.summary`).

    Every field but ``method`` is None (``no_stall`` False) for a predictor
    without a delay embedding (the baselines).

    Attributes
    ----------
    method : str
        The registered name (``"kernel"``, ``"lds"``, ...).
    estimate : EmbeddingEstimate or None
        Lag and dimension of every channel as estimated (or given), and which
        channels are constant.
    active : np.ndarray [shape=(C,)] bool or None
        The channels embedded (those that move).
    layout : DelayLayout or None
        The embedding used for the active channels, after the span cap; None
        when no channel moves.
    cap : CapReport or None
        How the span was capped for a short input (``n_capped`` channels changed).
    attractor_rows : int or None
        Training rows searched for neighbours.
    neighbours, bandwidth : int, float or None
        N_n and h as used (chosen by ``auto`` or skill selection when asked).
    selection : SkillSelection or None
        The evidence of ``select="skill"``.
    no_stall : bool
        Whether the no-stall guard is on (:mod:`chaosynth.predict.no_stall`).
    stall_window, stall_memory : int or None
        Its settings, as fitted (the loop rule sets them).
    loop_period : float or None
        Dominant period (samples) found by the loop rule; None without it
        (``nan`` when the search found none).
    """

    method: str
    estimate: EmbeddingEstimate | None = None
    active: np.ndarray | None = None
    layout: DelayLayout | None = None
    cap: CapReport | None = None
    attractor_rows: int | None = None
    neighbours: int | None = None
    bandwidth: float | None = None
    selection: Any = None
    no_stall: bool = False
    stall_window: int | None = None
    stall_memory: int | None = None
    loop_period: float | None = None


@runtime_checkable
class Predictor(Protocol):
    """Protocol of every forecasting method.

    Methods
    -------
    fit(x)
        Learn from ``x [shape=(T, C)]`` (float64); returns ``self``.
    forecast(steps, *, start=None)
        Return ``[shape=(steps, C)]`` new samples that continue the training
        series from frame ``start`` (default: the last frame, ``T - 1``), i.e.
        row 0 of the result is the prediction of frame ``start + 1``.
    summary()
        A :class:`ModelSummary` of what the fitted model chose (embedding,
        neighbours, no-stall settings, ...), so that callers never read a
        model's private state.
    """

    name: str

    def fit(self, x: np.ndarray) -> Predictor:  # pragma: no cover - protocol
        """Learn from ``x [shape=(T, C)]``; returns ``self``."""
        ...

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:  # pragma: no cover
        """Return ``[shape=(steps, C)]`` new samples continuing the series from frame ``start``."""
        ...

    def summary(self) -> ModelSummary:  # pragma: no cover - protocol
        """A :class:`ModelSummary` of what the fitted model chose."""
        ...


class Baseline:
    """Mixin of the predictors without a delay embedding: their :meth:`summary` names the method only."""

    name: str

    def summary(self) -> ModelSummary:
        """A :class:`ModelSummary` with only ``method`` set."""
        return ModelSummary(method=self.name)


_REGISTRY: dict[str, Callable[..., Predictor]] = {}

_P = TypeVar("_P", bound=Predictor)


def register(name: str) -> Callable[[type[_P]], type[_P]]:
    """Class decorator adding a predictor factory to the registry under ``name`` (and setting its ``name``)."""

    def deco(cls: type[_P]) -> type[_P]:
        _REGISTRY[name] = cls
        cls.name = name
        return cls

    return deco


def _load_builtin() -> None:
    # Importing the modules registers their classes; done lazily to avoid cycles.
    import importlib

    for mod in ("kernel", "naive", "lds", "linear", "video_texture"):
        try:
            importlib.import_module(f"chaosynth.predict.{mod}")
        except ModuleNotFoundError as exc:  # a baseline module not written yet
            if exc.name != f"chaosynth.predict.{mod}":
                raise


def available_methods() -> list[str]:
    """Names accepted by :func:`make_predictor`, sorted."""
    _load_builtin()
    return sorted(_REGISTRY)


def make_predictor(name: str, **options: Any) -> Predictor:
    """Build the predictor registered as ``name`` with keyword ``options``.

    Raises
    ------
    ParameterError
        If ``name`` is unknown (the message lists the known names).

    Examples
    --------
    >>> import numpy as np
    >>> from chaosynth.predict import make_predictor
    >>> t = np.arange(450)
    >>> x = np.stack([np.sin(2 * np.pi * t / 25), np.cos(2 * np.pi * t / 25)], axis=1)
    >>> model = make_predictor("kernel").fit(x[:400])
    >>> future = model.forecast(50)
    >>> future.shape, bool(np.abs(future - x[400:]).max() < 1e-6)
    ((50, 2), True)
    """
    _load_builtin()
    try:
        factory = _REGISTRY[name]
    except KeyError:
        raise ParameterError(f"method: unknown method {name!r}; choose one of {', '.join(sorted(_REGISTRY))}") from None
    return factory(**options)


def check_start(start: int | None, n_frames: int) -> int:
    """Resolve a ``start`` frame index (None -> last) and validate it."""
    if start is None:
        return n_frames - 1
    start = int(start)
    if start < 0:
        start += n_frames
    if not 0 <= start < n_frames:
        raise ParameterError(f"start: frame {start} is outside the training series of {n_frames} frames")
    return start


def check_steps(steps: int) -> int:
    """``steps`` as an int; :class:`ParameterError` if negative."""
    steps = int(steps)
    if steps < 0:
        raise ParameterError(f"steps: must be >= 0, got {steps}")
    return steps
