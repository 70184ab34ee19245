"""chaosynth.plots: the numbers behind the pictures, and the old import paths."""

from __future__ import annotations

import numpy as np


def test_delay_points_are_lagged_copies():
    from chaosynth.plots import delay_points

    x = np.arange(10.0)
    pts = delay_points(x, 2)
    assert pts.shape == (6, 3)
    assert np.array_equal(pts[:, 0], x[:6]) and np.array_equal(pts[:, 2], x[4:])


def test_attractor_projection_keeps_distances_of_a_3d_cloud():
    from chaosynth.plots.video_analysis import attractor_projection

    rng = np.random.default_rng(0)
    rows = rng.normal(size=(50, 3)) * [5.0, 2.0, 0.5]
    traj = rows[:7] + 0.1
    view = attractor_projection(rows, traj, rows[-1], (0, 4, 0, 4))
    # a 3-D cloud projected on its 3 principal axes: a rotation, distances kept
    d = np.linalg.norm(rows[:, None] - rows[None], axis=-1)
    dp = np.linalg.norm(view.rows[:, None] - view.rows[None], axis=-1)
    assert np.allclose(d, dp)
    assert np.allclose(view.explained.sum(), 1.0) and np.all(np.diff(view.explained) <= 0)
    assert view.trajectory.shape == (7, 3) and view.width == 3 and view.box == (0, 4, 0, 4)


def test_attractor_projection_pads_low_rank_rows():
    from chaosynth.plots.video_analysis import attractor_projection

    rows = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])
    view = attractor_projection(rows, rows[:1], rows[0], (0, 1, 0, 1))
    assert view.rows.shape == (3, 3) and np.allclose(view.rows[:, 2], 0.0)


def test_old_paths_are_the_new_objects():
    import chaosynth.plots_video as old_video
    from chaosynth import plots
    from chaosynth.plots import series_analysis, video_analysis

    assert plots.plot_series_analysis is series_analysis.plot_series_analysis
    assert old_video.plot_video_analysis is video_analysis.plot_video_analysis
    assert old_video.PixelCurves is video_analysis.PixelCurves


def test_plot_series_analysis_writes_a_png(tmp_path):
    from chaosynth.embedding import estimate_embedding
    from chaosynth.plots import plot_series_analysis

    t = np.arange(300)
    x = np.stack([np.sin(t / 5.0), np.cos(t / 7.0)], axis=1)
    est = estimate_embedding(x, keep_curves=True)
    plot_series_analysis(tmp_path / "a.png", x, est, names=["s", "c"])
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]  # no temporary left
