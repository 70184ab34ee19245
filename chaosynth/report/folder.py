"""Write the ``evaluate --report`` folder (atomically: a failure leaves no partial report).

What goes in it is described in :mod:`chaosynth.report`.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from chaosynth.evaluation.protocol import Evaluation
from chaosynth.io.atomic import atomic_path
from chaosynth.jsonsafe import jsonable
from chaosynth.plots.evaluation import (
    _mocap_channels_plot,
    _mocap_heldout_plot,
    _series_plots,
    _video_contact_sheet,
    _video_heldout_plot,
    _video_long_plot,
    _video_long_sheet,
)
from chaosynth.report.clips import _mocap_clips, _video_clips
from chaosynth.report.page import _page

__all__ = ["write_report"]


def write_report(directory: str | os.PathLike[str], ev: Evaluation, summary: dict, *, title: str) -> Path:
    """Write the report folder for an :class:`~chaosynth.evaluate.Evaluation`.

    Parameters
    ----------
    directory : path
        The folder to create (replaced atomically if it exists; callers check
        ``--force``).
    ev : Evaluation
        Built with ``keep_outputs=True``.
    summary : dict
        The JSON summary printed by ``evaluate --json``.
    title : str

    Returns
    -------
    Path
        ``directory / "report.html"``.
    """
    with atomic_path(directory, directory=True) as tmp:
        pictures: list[tuple[str, str]] = []
        clips: dict = {}
        if ev.kind == "video":
            for caption, fn in (("Held-out error per frame", lambda: _video_heldout_plot(tmp, ev)),
                                ("Held-out frames at horizons 1, 5, 10, 25 and the last", lambda: _video_contact_sheet(tmp, ev)),
                                ("Long synthesis statistics", lambda: _video_long_plot(tmp, ev, summary)),
                                ("Long synthesis contact sheet: the last source frame, the first 3 synthesized "
                                 "frames and the frames at 1.5x and 3x the input length",
                                 lambda: _video_long_sheet(tmp, ev))):  # fmt: skip
                name = fn()
                if name:
                    pictures.append((caption, name))
            clips = _video_clips(tmp, ev)
        elif ev.kind == "mocap":
            for caption, fn in (("Held-out error over time", lambda: _mocap_heldout_plot(tmp, ev)),
                                ("Long synthesis: the three most active joint angles", lambda: _mocap_channels_plot(tmp, ev))):  # fmt: skip
                name = fn()
                if name:
                    pictures.append((caption, name))
            clips = _mocap_clips(tmp, ev)
        else:
            pictures = _series_plots(tmp, ev)
        (tmp / "summary.json").write_text(json.dumps(jsonable(summary), allow_nan=False, default=str), encoding="utf-8")
        (tmp / "report.html").write_text(_page(title, summary, pictures, clips), encoding="utf-8")
    return Path(directory) / "report.html"
