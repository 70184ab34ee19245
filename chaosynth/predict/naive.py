"""Naive baselines: looping the clip and freezing a frame.

``"loop"`` is the naive repetition of the clip (paper Fig. 1): continuing from
frame ``start`` it plays ``start + 1, ..., T - 1, 0, 1, ...`` cyclically, with one
visible jump (frame ``T - 1`` -> frame 0) per repetition.  ``"last"`` repeats
frame ``start`` (zero-velocity forecast).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.predict.base import check_start, check_steps, register
from chaosynth.validation import as_series, require_fitted

__all__ = ["LoopPredictor", "LastFramePredictor"]


@register("loop")
class LoopPredictor:
    """Cyclic repetition of the training clip.

    ``forecast(steps, start=s)[k] == x[(s + 1 + k) % T]``.

    Attributes (after fit)
    ----------------------
    frames : ndarray [shape=(T, C)]
        A copy of the training clip.
    """

    name = "loop"

    def __init__(self) -> None:
        self.frames: np.ndarray | None = None

    def fit(self, x: ArrayLike) -> LoopPredictor:
        """Store a copy of ``x [shape=(T, C)]`` (T >= 1)."""
        self.frames = as_series(x, "x", min_length=1).copy()
        return self

    def indices(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """Source-frame index of every forecast row, ``[shape=(steps,)]``."""
        require_fitted(self, "frames")
        assert self.frames is not None  # for mypy: fitted
        steps = check_steps(steps)
        t = self.frames.shape[0]
        start = check_start(start, t)
        idx: np.ndarray = (start + 1 + np.arange(steps)) % t
        return idx

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """Frames ``start + 1, start + 2, ...`` modulo T; returns ``[shape=(steps, C)]``."""
        idx = self.indices(steps, start=start)
        assert self.frames is not None  # for mypy: indices() checked it
        frames: np.ndarray = self.frames[idx]
        return frames


@register("last")
class LastFramePredictor:
    """Zero-velocity forecast: every row equals frame ``start``.

    Attributes (after fit)
    ----------------------
    frames : ndarray [shape=(T, C)]
        A copy of the training clip.
    """

    name = "last"

    def __init__(self) -> None:
        self.frames: np.ndarray | None = None

    def fit(self, x: ArrayLike) -> LastFramePredictor:
        """Store a copy of ``x [shape=(T, C)]`` (T >= 1)."""
        self.frames = as_series(x, "x", min_length=1).copy()
        return self

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """``steps`` copies of frame ``start``; returns ``[shape=(steps, C)]``."""
        require_fitted(self, "frames")
        assert self.frames is not None  # for mypy: fitted
        steps = check_steps(steps)
        start = check_start(start, self.frames.shape[0])
        return np.repeat(self.frames[start][None, :], steps, axis=0)
