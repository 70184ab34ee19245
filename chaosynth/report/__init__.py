"""The ``evaluate --report DIR`` folder: report.html, PNG plots and side-by-side clips.

Everything is linked relatively, so ``report.html`` opens from the file system
with no server; the folder is written atomically (a failure leaves no partial
report and an existing one untouched).

Contents
--------
``report.html``
    The summary table (best held-out and in-sample figures in bold), the
    column notes, the pictures and the clips.
``summary.json``
    The same figures as ``evaluate --json``.
``heldout_errors.png``, ``heldout_frames.png``, ``long_stats.png``, ...
    Error curves over the forecast horizon, contact sheets, long-run
    statistics (titled axes with units, legends).
``long_contact_sheet.png``
    Videos: per method the last source frame, the first 3 synthesized frames
    and the frames at 1.5x and 3x the input length
    (:mod:`chaosynth.contact_sheet`).
``heldout.mp4`` / ``heldout.gif``, ``long.mp4`` / ``long.gif``
    Each method's output side by side with the source (videos: the frames;
    motion capture: stick figures); a tile's label strip turns orange while it
    shows synthesized frames.

Modules: :mod:`~chaosynth.report.folder` (:func:`write_report`),
:mod:`~chaosynth.report.clips` (:func:`tile_clips` and the clips),
:mod:`~chaosynth.report.page` (the HTML); the figures are in
:mod:`chaosynth.plots.evaluation`.
"""

from __future__ import annotations

from chaosynth.plots.backend import _plt as _plt
from chaosynth.plots.evaluation import (
    _horizon_lines as _horizon_lines,
    _mocap_channels_plot as _mocap_channels_plot,
    _mocap_heldout_plot as _mocap_heldout_plot,
    _save as _save,
    _series_plots as _series_plots,
    _video_contact_sheet as _video_contact_sheet,
    _video_heldout_plot as _video_heldout_plot,
    _video_long_plot as _video_long_plot,
    _video_long_sheet as _video_long_sheet,
)
from chaosynth.report.clips import (
    LABEL_H as LABEL_H,
    MAX_GIF_FRAMES as MAX_GIF_FRAMES,
    SOURCE_COLOUR as SOURCE_COLOUR,
    SYNTH_COLOUR as SYNTH_COLOUR,
    _mocap_clips as _mocap_clips,
    _resize as _resize,
    _to_rgb as _to_rgb,
    _video_clips as _video_clips,
    _write_clip as _write_clip,
    tile_clips,
)
from chaosynth.report.folder import write_report
from chaosynth.report.page import (
    _BETTER as _BETTER,
    _CSS as _CSS,
    _best_cells as _best_cells,
    _page as _page,
    _table_html as _table_html,
)

__all__ = ["write_report", "tile_clips"]
