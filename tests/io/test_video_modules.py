"""The old import paths of the split modules keep every name they had (io.video, report, plots, plots_video)."""

from __future__ import annotations

import importlib

import pytest

OLD_NAMES = {
    "chaosynth.io.video": (
        "Clip VideoInfo VideoWriter SUPPORTED_OUTPUTS DEFAULT_FPS output_kind iter_video_frames probe_video "
        "read_video write_video _GRAY_FORMATS _PNG_SUFFIXES _name _short _release_av_thread_state _natural_key "
        "_rgb_to_gray _is_gray_format _fps_of _AVSource _PNGSource _open_source _check_size _output_kind "
        "_frame_to_uint8 _AVBackend _GIFBackend _PNGBackend"
    ),
    "chaosynth.report": (
        "write_report tile_clips MAX_GIF_FRAMES LABEL_H SYNTH_COLOUR SOURCE_COLOUR _to_rgb _resize _write_clip "
        "_save _horizon_lines _video_heldout_plot _video_contact_sheet _video_long_plot _video_long_sheet "
        "_video_clips _mocap_heldout_plot _mocap_channels_plot _mocap_clips _series_plots _BETTER _best_cells "
        "_table_html _CSS _page _plt"
    ),
    "chaosynth.plots": "_plt _save delay_points plot_series_analysis",
    "chaosynth.plots_video": "AttractorView PixelCurves attractor_projection plot_video_analysis _map _plt _save",
}

NEW_HOMES = {
    ("chaosynth.io.video", "read_video"): "chaosynth.io.video_read",
    ("chaosynth.io.video", "VideoWriter"): "chaosynth.io.video_write",
    ("chaosynth.io.video", "_AVSource"): "chaosynth.io._pyav",
    ("chaosynth.report", "write_report"): "chaosynth.report.folder",
    ("chaosynth.report", "tile_clips"): "chaosynth.report.clips",
    ("chaosynth.report", "_page"): "chaosynth.report.page",
    ("chaosynth.report", "_series_plots"): "chaosynth.plots.evaluation",
    ("chaosynth.plots", "plot_series_analysis"): "chaosynth.plots.series_analysis",
    ("chaosynth.plots_video", "plot_video_analysis"): "chaosynth.plots.video_analysis",
}


@pytest.mark.parametrize("module", sorted(OLD_NAMES))
def test_old_paths_keep_their_names(module):
    mod = importlib.import_module(module)
    missing = [n for n in OLD_NAMES[module].split() if not hasattr(mod, n)]
    assert not missing, f"{module} lost {missing}"


@pytest.mark.parametrize(("old", "new"), sorted(NEW_HOMES.items()))
def test_old_names_are_the_new_objects(old, new):
    module, name = old
    assert getattr(importlib.import_module(module), name) is getattr(importlib.import_module(new), name)
