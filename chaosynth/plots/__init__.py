"""Diagnostic pictures (matplotlib, imported lazily, Agg backend, written atomically).

Every figure has titled axes with units and a legend, so it reads without the code.

Modules
-------
``backend``
    ``_plt`` (matplotlib with Agg, imported on first use) and ``_save`` (atomic PNG).
``series_analysis``
    ``chaosynth analyze SERIES --plot``: :func:`plot_series_analysis`.
``video_analysis``
    ``chaosynth analyze VIDEO --plot``: :func:`~chaosynth.plots.video_analysis.plot_video_analysis`
    (also importable from ``chaosynth.plots_video``).
``evaluation``
    The figures of the ``evaluate --report`` folder.

Importing this package does not import matplotlib.
"""

from __future__ import annotations

from chaosynth.plots.backend import _plt as _plt, _save as _save
from chaosynth.plots.series_analysis import delay_points, plot_series_analysis

__all__ = ["delay_points", "plot_series_analysis"]
