"""The predictor interface shared by the kernel model and every baseline.

A predictor is fitted on a multivariate series ``x [shape=(T, C)]`` (T time steps,
C channels: pixels of a frame or patch, body channels, ...) and forecasts new
samples that follow a chosen frame of that series.  Baselines and the kernel
model are interchangeable, so ``--method`` and ``evaluate`` need no special cases.
"""

from __future__ import annotations

from typing import Callable, Protocol, runtime_checkable

import numpy as np

from chaosynth.errors import ParameterError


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
    """

    name: str

    def fit(self, x: np.ndarray) -> Predictor:  # pragma: no cover - protocol
        ...

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:  # pragma: no cover
        ...


_REGISTRY: dict[str, Callable[..., Predictor]] = {}


def register(name: str):
    """Class decorator adding a predictor factory to the registry under ``name``."""

    def deco(cls):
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


def make_predictor(name: str, **options) -> Predictor:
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
        raise ParameterError(
            f"method: unknown method {name!r}; choose one of {', '.join(sorted(_REGISTRY))}"
        ) from None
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
    steps = int(steps)
    if steps < 0:
        raise ParameterError(f"steps: must be >= 0, got {steps}")
    return steps
