"""``chaosynth analyze VIDEO``: per-pixel delay/dimension maps, one pixel's curves, a patch's attractor."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main

TREE = Path(__file__).resolve().parents[2] / "samples" / "tree.avi"


@pytest.fixture(scope="module")
def clips(tmp_path_factory):
    """A 40x40 grey and a 32x32 colour crop of the bundled tree.avi (40 frames), as lossless AVIs."""
    from chaosynth.io.video import read_video, write_video

    d = tmp_path_factory.mktemp("clips")
    grey = read_video(TREE, gray=True, max_frames=40).frames[:, 100:140, 140:180]
    colour = read_video(TREE, max_frames=40).frames[:, 100:132, 140:172]
    write_video(d / "grey.avi", grey, 15.0)
    write_video(d / "colour.avi", colour, 15.0)
    return d / "grey.avi", d / "colour.avi"


def _run(*args):
    return CliRunner().invoke(main, list(map(str, args)))


def test_plot_and_json(clips, tmp_path):
    grey, _ = clips
    png = tmp_path / "analysis.png"
    res = _run("analyze", grey, "--plot", png, "--pixel", "20,21", "--json", "-q")
    assert res.exit_code == 0, res.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    out = json.loads(res.stdout)
    assert out["frames"] == 40 and out["size"] == [40, 40, 1]
    assert out["analysed"] == {"pixels": 1600, "channels": 1600, "stride": 1, "gray": True, "note": None}
    for key in ("lag", "dim"):
        s = out[key]
        assert s["min"] <= s["median"] <= s["max"]
        assert sum(s["histogram"].values()) == 1600 - out["constant_channels"]
    pix = out["pixel"]
    assert (pix["row"], pix["col"], pix["chosen_by"]) == (20, 21, "--pixel")
    ch = pix["channels"][0]
    assert ch["channel"] == "grey" and ch["lag"] >= 1 and ch["dim"] >= 1
    assert len(ch["mi"]) == out["max_lag"] + 1 and ch["mi"][0] == max(ch["mi"])
    att = out["attractor"]
    assert att["box"] == [8, 33, 9, 34] and att["embedding_width"] >= 625
    assert len(att["explained_variance"]) == 3 and 0 < sum(att["explained_variance"]) <= 1 + 1e-9
    assert out["plot"] == str(png)


def test_colour_clip_text_output(clips):
    _, colour = clips
    res = _run("analyze", colour)
    assert res.exit_code == 0, res.output
    assert "delay τ (frames)" in res.stdout and "dimension d" in res.stdout
    assert all(f" {c}: τ " in res.stdout for c in "RGB")  # the chosen (most active) pixel, per channel


def test_large_frames_are_subsampled_and_said_so(tmp_path, rng):
    from chaosynth.io.video import write_video

    t, h, w = 20, 140, 136
    x = np.cumsum(rng.standard_normal((t, h, w)), axis=0)
    frames = np.clip(128 + 10 * x, 0, 255).astype(np.uint8)
    path = tmp_path / "big.avi"
    write_video(path, frames, 25.0)
    res = _run("analyze", path, "--json", "-q")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["analysed"]["stride"] == 2 and out["analysed"]["pixels"] == 70 * 68
    assert "one pixel in 2" in out["analysed"]["note"]
    assert out["attractor"] is None and out["plot"] is None  # no --plot: no model fitted


def test_bad_pixel_and_missing_file(clips, tmp_path):
    grey, _ = clips
    for pixel in ("40,0", "abc", "1"):
        res = _run("analyze", grey, "--pixel", pixel)
        assert res.exit_code == 1
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("Error: --pixel"), res.output
    res = _run("analyze", tmp_path / "nope.avi")
    assert res.exit_code == 1 and "no such file" in res.output
