"""Naive baselines: looping the clip and freezing a frame.

``"loop"`` is the naive repetition of the clip (paper Fig. 1): continuing from
frame ``start`` it plays ``start + 1, ..., T - 1, 0, 1, ...`` cyclically, with one
visible jump (frame ``T - 1`` -> frame 0) per repetition.  ``"last"`` repeats
frame ``start`` (zero-velocity forecast).
"""

from __future__ import annotations

from typing import Self

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.predict.base import Baseline, check_start, check_steps, register
from chaosynth.validation import as_series, require_fitted

__all__ = ["LoopPredictor", "LastFramePredictor"]


class _ClipReplay(Baseline):
    """What both baselines share: ``fit`` keeps a copy of the training clip, ``forecast`` replays frames of it."""

    name: str

    def __init__(self) -> None:
        self.frames: np.ndarray | None = None

    def fit(self, x: ArrayLike) -> Self:
        """Store a copy of ``x [shape=(T, C)]`` (T >= 1)."""
        self.frames = as_series(x, "x", min_length=1).copy()
        return self

    def _fitted_frames(self) -> np.ndarray:
        require_fitted(self, "frames")
        assert self.frames is not None  # for mypy: require_fitted raised otherwise
        return self.frames


@register("loop")
class LoopPredictor(_ClipReplay):
    """Cyclic repetition of the training clip.

    ``forecast(steps, start=s)[k] == x[(s + 1 + k) % T]``.

    Attributes (after fit)
    ----------------------
    frames : ndarray [shape=(T, C)]
        A copy of the training clip.
    """

    name = "loop"

    def indices(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """Source-frame index of every forecast row, ``[shape=(steps,)]``."""
        t = self._fitted_frames().shape[0]
        steps = check_steps(steps)
        start = check_start(start, t)
        idx: np.ndarray = (start + 1 + np.arange(steps)) % t
        return idx

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """Frames ``start + 1, start + 2, ...`` modulo T; returns ``[shape=(steps, C)]``."""
        idx = self.indices(steps, start=start)
        frames: np.ndarray = self._fitted_frames()[idx]
        return frames


@register("last")
class LastFramePredictor(_ClipReplay):
    """Zero-velocity forecast: every row equals frame ``start``.

    Attributes (after fit)
    ----------------------
    frames : ndarray [shape=(T, C)]
        A copy of the training clip.
    """

    name = "last"

    def forecast(self, steps: int, *, start: int | None = None) -> np.ndarray:
        """``steps`` copies of frame ``start``; returns ``[shape=(steps, C)]``."""
        frames = self._fitted_frames()
        steps = check_steps(steps)
        start = check_start(start, frames.shape[0])
        return np.repeat(frames[start][None, :], steps, axis=0)
