"""Argument checks shared by the public numerical functions.

Errors name the argument and the shape or value it got, in the spirit of
statsmodels' ``array_like``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError


def as_series(x: ArrayLike, name: str = "x", *, min_length: int = 2, ndim: int = 2) -> np.ndarray:
    """Return ``x`` as a finite float64 array of shape ``(T, C)`` (or ``(T,)``).

    Parameters
    ----------
    x : array_like
        A series: ``(T,)`` is taken as one channel when ``ndim == 2``.
    name : str
        Argument name used in error messages.
    min_length : int
        Smallest accepted T.
    ndim : {1, 2}
        Dimensionality of the returned array.

    Raises
    ------
    ParameterError
        Not numeric, wrong number of dimensions, too short, NaN or infinite values.
    """
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected a numeric array, got {type(x).__name__}") from None
    if ndim == 2 and arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != ndim:
        raise ParameterError(f"{name}: expected a {ndim}-D array, got shape {arr.shape}")
    if arr.shape[0] < min_length:
        raise ParameterError(f"{name}: needs at least {min_length} time steps, got shape {arr.shape}")
    if ndim == 2 and arr.shape[1] < 1:
        raise ParameterError(f"{name}: has no channels, shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ParameterError(
            f"{name}: contains NaN or infinite values (first at index {tuple(int(i) for i in bad)}), shape {arr.shape}"
        )
    return arr


def positive_int(value: Any, name: str, *, minimum: int = 1) -> int:
    """Validate an integer option that must be ``>= minimum``."""
    try:
        iv = int(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected an integer, got {value!r}") from None
    if iv != value and not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{name}: expected an integer, got {value!r}")
    if iv < minimum:
        raise ParameterError(f"{name}: must be >= {minimum}, got {iv}")
    return iv


def positive_float(value: Any, name: str) -> float:
    """``value`` as a float; :class:`ParameterError` unless it is a positive finite number."""
    try:
        fv = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected a number, got {value!r}") from None
    if not np.isfinite(fv) or fv <= 0:
        raise ParameterError(f"{name}: must be a positive finite number, got {value!r}")
    return fv


def unit_interval(value: Any, name: str, interval: str = "(0, 1)") -> float:
    """Validate a number in an interval from 0 to 1, written as the message shows it.

    ``interval`` is ``"(0, 1)"``, ``"(0, 1]"``, ``"[0, 1)"`` or ``"[0, 1]"``: a
    parenthesis leaves that end out.  NaN is refused.
    """
    if interval not in ("(0, 1)", "(0, 1]", "[0, 1)", "[0, 1]"):
        raise ValueError(f"interval: not one of the four forms, got {interval!r}")
    try:
        fv = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected a number in {interval}, got {value!r}") from None
    above = 0.0 < fv if interval[0] == "(" else 0.0 <= fv
    below = fv < 1.0 if interval[-1] == ")" else fv <= 1.0
    if not (above and below):
        raise ParameterError(f"{name}: expected a number in {interval}, got {fv!r}")
    return fv


def check_seed(seed: Any) -> int:
    """Validate a ``seed`` option (a non-negative integer)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ParameterError(f"seed: expected a non-negative integer, got {seed!r}")
    if seed < 0:
        raise ParameterError(f"seed: expected a non-negative integer, got {seed!r}")
    return int(seed)


def check_bool(value: Any, name: str) -> bool:
    """A true boolean option (``bool("no")`` is True: strings and numbers are refused)."""
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"{name}: expected True or False, got {value!r}")
    return bool(value)


def require_fitted(obj: Any, attr: str) -> None:
    """Raise the project's error when ``obj`` has not been fitted (``attr`` still unset)."""
    if getattr(obj, attr, None) is None:
        raise ParameterError(f"{obj.name}: not fitted; call fit(x) before forecast")
