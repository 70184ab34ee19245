"""chaosynth.analysis: the library functions behind ``chaosynth analyze`` (the CLI prints what they return)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.analysis import analyze_series, analyze_video
from chaosynth.cli.main import main
from chaosynth.errors import InputError


def _one_moving_pixel(t=60, h=12, w=10, row=3, col=5):
    frames = np.full((t, h, w, 1), 100, dtype=np.uint8)
    frames[:, row, col, 0] = (128 + 100 * np.sin(2 * np.pi * np.arange(t) / 12.0)).round().astype(np.uint8)
    return frames


def test_video_analysis_finds_the_only_moving_pixel():
    res = analyze_video(_one_moving_pixel(), source="clip.avi", fps=25.0)
    s = res.summary
    assert s["pixel"]["row"] == 3 and s["pixel"]["col"] == 5
    assert s["pixel"]["chosen_by"] == "largest temporal standard deviation"
    assert s["constant_channels"] == 12 * 10 - 1 and res.constant_map.sum() == 12 * 10 - 1
    assert not res.constant_map[3, 5]
    assert s["analysed"] == {"pixels": 120, "channels": 120, "stride": 1, "gray": True, "note": None}
    assert s["attractor"] is None and res.attractor is None  # not asked for
    json.dumps(s, allow_nan=False)


def test_video_analysis_errors():
    frames = _one_moving_pixel()
    with pytest.raises(InputError, match="outside the 12x10"):
        analyze_video(frames, pixel=(12, 0))
    with pytest.raises(InputError, match="no motion"):
        analyze_video(np.zeros((20, 4, 4, 1), np.uint8), source="still.avi")
    with pytest.raises(InputError, match="at least 12"):
        analyze_video(frames[:5])


def test_series_analysis_is_what_the_command_prints(samples):
    from chaosynth.io.series import read_series

    path = samples / "laser.dat"
    series = read_series(path)
    lib = analyze_series(series.values, names=series.names, source=str(path), select="mi-fnn")
    assert lib.selection is None and len(lib.summary["channels"]) == series.values.shape[1]
    out = CliRunner().invoke(main, ["analyze", str(path), "--select", "mi-fnn", "--json", "-q"])
    assert out.exit_code == 0, out.output
    assert json.loads(out.stdout) == json.loads(json.dumps(lib.summary))
    with pytest.raises(InputError, match="--max-lag 99 is too large for 50 samples"):
        analyze_series(series.values[:50], max_lag=99, source=str(path))
