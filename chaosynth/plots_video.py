"""Diagnostic pictures of a video's phase-space analysis: now :mod:`chaosynth.plots.video_analysis`.

This module keeps the old import path.
"""

from __future__ import annotations

from chaosynth.plots.backend import _plt as _plt, _save as _save
from chaosynth.plots.video_analysis import (
    AttractorView,
    PixelCurves,
    _map as _map,
    attractor_projection,
    plot_video_analysis,
)

__all__ = ["AttractorView", "PixelCurves", "attractor_projection", "plot_video_analysis"]
