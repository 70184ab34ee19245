"""chaosynth.report.write_report: the folder's files, and no partial folder on failure."""

from __future__ import annotations

import json

import numpy as np
import pytest

from chaosynth.report import write_report


@pytest.fixture(scope="module")
def series_eval():
    from chaosynth.evaluate import evaluate_series
    from chaosynth.params import PredictParams

    t = np.arange(160)
    x = np.stack([np.sin(2 * np.pi * t / 20.0), np.cos(2 * np.pi * t / 13.0)], axis=1)
    return evaluate_series(
        x, {"last": PredictParams(method="last"), "loop": PredictParams(method="loop")}, length=1.5, keep_outputs=True
    )


def test_series_report_folder(series_eval, tmp_path):
    summary = {"input": "two.csv", **series_eval.summary}
    out = write_report(tmp_path / "rep", series_eval, summary, title="two.csv")
    assert out == tmp_path / "rep" / "report.html"
    names = {p.name for p in (tmp_path / "rep").iterdir()}
    assert {"report.html", "summary.json", "heldout.png", "heldout_errors.png", "long.png"} <= names
    for png in ("heldout.png", "heldout_errors.png", "long.png"):
        assert (tmp_path / "rep" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f'src="{png}"' in out.read_text()
    assert json.loads((tmp_path / "rep" / "summary.json").read_text())["heldout"].keys() == {"last", "loop"}


def test_failure_leaves_an_existing_report_untouched(series_eval, tmp_path):
    rep = tmp_path / "rep"
    write_report(rep, series_eval, {"input": "x", **series_eval.summary}, title="x")
    before = {p.name: p.read_bytes() for p in rep.iterdir()}
    broken = {"input": "x", **series_eval.summary}
    del broken["long_frames"]  # the page needs it: fails after the pictures are drawn
    with pytest.raises(KeyError):
        write_report(rep, series_eval, broken, title="x")
    assert {p.name: p.read_bytes() for p in rep.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]
