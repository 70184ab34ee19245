"""chaosynth.report.page: the best value of a column in bold, text escaped, every section present."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.report import _best_cells, _page


def test_best_cells_follow_each_columns_direction():
    cols = [("", "method"), ("held-out", "MSE@1"), ("held-out", "PSNR@1"), ("long", "std"), ("in-sample", "SSIM")]
    rows = [["a", "3.0", "20.0", "1.0", "0.5"],
            ["b", "1.0", "30.0", "0.1", "nan"],
            ["c", "1.0", "-", "9.0", "0.7"]]  # fmt: skip
    best = _best_cells(cols, rows)
    # MSE: lower is better, ties both bold; PSNR: higher; long columns never; NaN and '-' skipped
    assert best == {(1, 1), (2, 1), (1, 2), (2, 4)}


@pytest.fixture(scope="module")
def series_summary():
    from chaosynth.evaluate import evaluate_series
    from chaosynth.params import PredictParams

    t = np.arange(160)
    x = np.sin(2 * np.pi * t / 20.0)[:, None]
    ev = evaluate_series(
        x, {"last": PredictParams(method="last"), "loop": PredictParams(method="loop")}, length=1.5, keep_outputs=True
    )
    return ev.summary


def test_page_has_the_table_notes_pictures_and_clips(series_summary):
    summary = {"input": "in<put>.csv", **series_summary}
    clips = {"long": {"mp4": "long.mp4", "gif": "long.gif", "gif_step": 3}}
    page = _page("a & b", summary, [("Caption <1>", "x.png")], clips)
    assert page.startswith("<!DOCTYPE html>") and page.endswith("</html>")
    assert "<title>chaosynth evaluate: a &amp; b</title>" in page
    assert "in&lt;put&gt;.csv" in page and "in<put>" not in page
    assert page.count("<tr>") == 2 + 2  # two header rows, one row per method
    assert "<b>" in page  # a best value is marked
    assert '<img src="x.png" alt="Caption &lt;1&gt;">' in page
    assert '<a href="long.mp4">long.mp4</a>' in page and "every 3th frame" in page
    assert '<a href="summary.json">' in page


def test_page_lists_failures(series_summary):
    summary = {**series_summary, "errors": {"loop": {"long": "diverged <badly>"}}}
    page = _page("t", summary, [], {})
    assert "<h3>Failures</h3>" in page and "loop long: diverged &lt;badly&gt;" in page
    assert "<h2>Pictures</h2>" not in page and "<h2>Clips</h2>" not in page
