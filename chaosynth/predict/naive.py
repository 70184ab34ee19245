"""Naive baselines: looping the clip and freezing a frame.

``"loop"`` is the naive repetition of the clip (paper Fig. 1): continuing from
frame ``start`` it plays ``start + 1, ..., T - 1, 0, 1, ...`` cyclically, with one
visible jump (frame ``T - 1`` -> frame 0) per repetition.  ``"last"`` repeats
frame ``start`` (zero-velocity forecast).
"""

from __future__ import annotations

import numpy as np

from chaosynth.predict.base import Baseline, check_start, check_steps, register
from chaosynth.validation import as_series, require_fitted

__all__ = ["LoopPredictor", "LastFramePredictor"]


@register("loop")
class LoopPredictor(Baseline):
    """Cyclic repetition of the training clip.

    ``forecast(steps, start=s)[k] == x[(s + 1 + k) % T]``.

    Attributes (after fit)
    ----------------------
    frames : ndarray [shape=(T, C)]
        A copy of the training clip.
    """

    name = "loop"

    def __init__(self):
        self.frames: np.ndarray | None = None

    def fit(self, x) -> LoopPredictor:
        """Store a copy of ``x [shape=(T, C)]`` (T >= 1)."""
        self.frames = as_series(x, "x", min_length=1).copy()
        return self

    def indices(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """Source-frame index of every forecast row, ``[shape=(steps,)]``."""
        require_fitted(self, "frames")
        steps = check_steps(steps)
        t = self.frames.shape[0]
        start = check_start(start, t)
        return (start + 1 + np.arange(steps)) % t

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """Frames ``start + 1, start + 2, ...`` modulo T; returns ``[shape=(steps, C)]``."""
        return self.frames[self.indices(steps, start=start)]


@register("last")
class LastFramePredictor(Baseline):
    """Zero-velocity forecast: every row equals frame ``start``.

    Attributes (after fit)
    ----------------------
    frames : ndarray [shape=(T, C)]
        A copy of the training clip.
    """

    name = "last"

    def __init__(self):
        self.frames: np.ndarray | None = None

    def fit(self, x) -> LastFramePredictor:
        """Store a copy of ``x [shape=(T, C)]`` (T >= 1)."""
        self.frames = as_series(x, "x", min_length=1).copy()
        return self

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """``steps`` copies of frame ``start``; returns ``[shape=(steps, C)]``."""
        require_fitted(self, "frames")
        steps = check_steps(steps)
        start = check_start(start, self.frames.shape[0])
        return np.repeat(self.frames[start][None, :], steps, axis=0)
