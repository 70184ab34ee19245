"""``chaosynth evaluate`` and :mod:`chaosynth.evaluate`: one split for every method, three protocols."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth import evaluate as E
from chaosynth.cli.main import main
from chaosynth.errors import ParameterError
from chaosynth.params import PredictParams


@pytest.fixture(scope="module")
def small_clip(tmp_path_factory):
    """40 grey frames of a 40x40 crop of the bundled tree.avi, as a lossless AVI."""
    from pathlib import Path

    from chaosynth.io.video import read_video, write_video

    src = Path(__file__).resolve().parents[2] / "samples" / "tree.avi"
    frames = read_video(src, gray=True, max_frames=40).frames[:, 100:140, 140:180]
    path = tmp_path_factory.mktemp("clip") / "tree_small.avi"
    write_video(path, frames, 15.0)
    return path, frames


def _run(*args):
    return CliRunner().invoke(main, list(map(str, args)))


def _one_line_error(res, code=1):
    assert res.exit_code == code, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("Error: "), res.output
    return lines[0]


# --------------------------------------------------------------------------- CLI on a real clip


@pytest.fixture(scope="module")
def video_json(small_clip):
    path, _ = small_clip
    res = _run("evaluate", path, "--methods", "kernel,lds,loop", "--length", "1.5", "--jobs", "1", "--json", "-q")
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_video_json_shape(video_json, small_clip):
    out = video_json
    assert out["input"] == str(small_clip[0])
    assert out["kind"] == "video" and out["frames"] == 40
    assert out["train_frames"] == round(0.67 * 40) == 27
    assert list(out["heldout"]) == ["kernel", "lds", "loop"]
    for m in ("kernel", "lds", "loop"):
        h = out["heldout"][m]
        for fig in ("mse", "psnr", "ssim"):
            assert set(h[fig]) >= {"1", "5", "10", "25", "all"}
            assert h[fig]["25"] is None  # only 13 held-out frames
            assert isinstance(h[fig]["all"], float)
        assert h["mse"]["1"] <= 255**2 and 0 <= h["ssim"]["all"] <= 1
        assert isinstance(h["valid_time"], int) and 0 <= h["valid_time"] <= 13
        long = out["long"][m]
        for key in (
            "std_ratio_min",
            "mean_drift_max",
            "saturation_excess",
            "jump_count_above_max",
            "near_copy_fraction",
            "spectrum_ratio",
            "histogram_ratio",
            "seam_ratio_change",
        ):
            assert key in long
        assert long["n_synth"] == 60 - 40
        for key in ("grain", "grain_first", "seam_score", "structure_ratio", "off_palette"):
            assert key in long  # appearance figures, beside the time statistics
        assert len(long["grain_first"]) == 5 and long["off_palette"] == 0.0  # grey clip
        assert isinstance(out["in_sample"][m]["mse"], float)
    # the loop baseline replays the clip: in-sample copying scores 0, and its long output is all copies
    assert out["in_sample"]["loop"]["mse"] == 0.0
    assert out["long"]["loop"]["near_copy_fraction"] == 1.0
    assert out["long"]["loop"]["structure_ratio"] >= 1.0  # replayed frames find themselves in the source
    assert 0.8 < out["long"]["loop"]["grain"] < 1.2
    assert any("copying the input scores 0" in n for n in out["notes"])
    assert out["errors"] == {}


def test_video_table_has_methods_as_rows(small_clip):
    path, _ = small_clip
    res = _run("evaluate", path, "--methods", "last,loop", "--length", "1.5", "-q")
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert "held-out" in lines[0] and "long" in lines[0] and "in-sample" in lines[0]
    assert lines[1].split()[:3] == ["method", "MSE@1", "MSE@5"]
    assert [ln.split()[0] for ln in lines[2:4]] == ["last", "loop"]
    assert any("copying the input scores 0" in ln for ln in lines)


def test_report_folder(small_clip, tmp_path):
    path, _ = small_clip
    rep = tmp_path / "rep"
    res = _run("evaluate", path, "--methods", "lds,loop", "--length", "1.5", "--report", rep, "--json", "-q")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["report"] == str(rep / "report.html")
    names = {p.name for p in rep.iterdir()}
    assert {
        "report.html",
        "summary.json",
        "heldout_errors.png",
        "heldout_frames.png",
        "long_stats.png",
        "heldout.mp4",
        "heldout.gif",
        "long.mp4",
        "long.gif",
        "long_contact_sheet.png",
    } <= names
    for png in rep.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    page = (rep / "report.html").read_text()
    links = re.findall(r'(?:src|href)="([^"]+)"', page)
    assert links and all("/" not in ln and (rep / ln).is_file() for ln in links)  # relative, all present
    assert "<table>" in page and "lds" in page
    assert json.loads((rep / "summary.json").read_text())["heldout"].keys() == {"lds", "loop"}
    # an existing report folder needs --force
    res = _run("evaluate", path, "--methods", "loop", "--length", "1.5", "--report", rep, "-q")
    assert "--force" in _one_line_error(res)


def test_bad_inputs(small_clip, tmp_path):
    path, _ = small_clip
    assert "no such file" in _one_line_error(_run("evaluate", tmp_path / "missing.avi"))
    for frac in ("0", "1", "1.5", "-0.2"):
        msg = _one_line_error(_run("evaluate", path, "--train-fraction", frac, "--methods", "loop"))
        assert "train fraction" in msg
    msg = _one_line_error(_run("evaluate", path, "--methods", "kernel,nope"))
    assert "unknown method 'nope'" in msg and "kernel" in msg
    assert "length" in _one_line_error(_run("evaluate", path, "--length", "1", "--methods", "loop"))
    msg = _one_line_error(_run("evaluate", path, "--train-fraction", "0.1", "--methods", "loop", "-q"))
    assert "training frame" in msg  # 4 of 40 frames are too few
    res = _run("evaluate", path, "--train-fraction", "abc")
    assert res.exit_code == 2


# --------------------------------------------------------------------------- mocap and series


def test_mocap_json_shape(samples):
    res = _run(
        "evaluate",
        samples / "07_01.amc",
        "--methods",
        "kernel,last",
        "--max-frames",
        "150",
        "--length",
        "1.5",
        "--json",
        "-q",
    )
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["kind"] == "mocap" and out["skeleton"].endswith("07.asf")  # CMU subject prefix
    assert out["train_frames"] == 100
    for m in ("kernel", "last"):
        h = out["heldout"][m]
        assert set(h["angle_deg"]) >= {"1", "5", "10", "25", "all"} and set(h["position_cm"]) >= {"1", "all"}
        assert h["angle_deg"]["1"] >= 0 and isinstance(h["valid_time"], int)
        assert "gait_period_worst_rel" in out["long"][m] and "near_copy_fraction" in out["long"][m]
        assert {"angle_deg", "position_cm"} <= set(out["in_sample"][m])
    # last freezes the pose: its error grows with the horizon
    assert out["heldout"]["last"]["angle_deg"]["25"] > out["heldout"]["last"]["angle_deg"]["1"]


def test_mocap_missing_skeleton(tmp_path, samples):
    amc = tmp_path / "walk.amc"
    amc.write_bytes((samples / "07_01.amc").read_bytes())
    assert "skeleton" in _one_line_error(_run("evaluate", amc, "--methods", "last"))


def test_series_json(samples):
    res = _run(
        "evaluate",
        samples / "laser.dat",
        "--methods",
        "kernel,last",
        "--max-frames",
        "600",
        "--length",
        "1.5",
        "--json",
        "-q",
    )
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["kind"] == "series" and out["train_frames"] == 402
    k, last = out["heldout"]["kernel"], out["heldout"]["last"]
    assert set(k["nrmse"]) >= {"1", "5", "10", "25", "50", "100", "all"}
    assert k["nrmse"]["10"] < last["nrmse"]["10"]  # the laser is predictable: beats persistence
    assert "in_sample" in out and "nrmse" in out["in_sample"]["kernel"]


# --------------------------------------------------------------------------- pure module


def test_split_point_and_in_sample_start():
    assert E.split_point(100, 0.67) == 67
    for bad in (0, 1, 1.2, -1, float("nan"), "x"):
        with pytest.raises(ParameterError, match="train fraction"):
            E.split_point(100, bad)
    with pytest.raises(ParameterError, match="at least 12"):
        E.split_point(20, 0.3)
    with pytest.raises(ParameterError, match="no held-out"):
        E.split_point(20, 0.99, min_train=1)
    assert E.in_sample_start(100) == 34


def test_prepare_frames_says_what_it_did():
    f = np.arange(10 * 8 * 12, dtype=np.uint8).reshape(10, 8, 12, 1)
    out, notes = E.prepare_frames(f, crop=(0, 2, 8, 8), downscale=2, max_frames=6)
    assert out.shape == (6, 4, 4, 1)
    assert notes == [
        "first 6 of 10 frames",
        "cropped to rows 0..7, columns 2..9 (8x8)",
        "downscaled 2x by 2x2 block means to 4x4",
    ]
    assert out[0, 0, 0, 0] == round(f[0, 0:2, 2:4, 0].mean())
    with pytest.raises(ParameterError, match="inside"):
        E.prepare_frames(f, crop=(0, 0, 9, 4))


def test_evaluate_video_known_answers(rng):
    # a clip of period 8 trained on 24 frames: looping the training part continues it exactly
    base = rng.integers(0, 255, size=(8, 16, 16, 1)).astype(np.uint8)
    frames = np.concatenate([base] * 5)
    ev = E.evaluate_video(
        frames,
        {"loop": PredictParams(method="loop"), "last": PredictParams(method="last")},
        train_fraction=0.6,
        length=1.5,
        keep_outputs=True,
    )
    assert ev.summary["train_frames"] == 24
    s = ev.summary
    assert s["heldout"]["loop"]["mse"]["all"] == 0.0 and s["heldout"]["loop"]["valid_time"] == s["test_frames"]
    assert s["heldout"]["last"]["mse"]["5"] > 0 and s["heldout"]["last"]["valid_time"] <= 1
    assert ev.heldout["loop"].shape == ev.heldout_truth.shape
    assert ev.long["loop"].shape == (20, 16, 16, 1)
    cols, rows = E.table(s)
    assert [r[0] for r in rows] == ["loop", "last"] and len(cols) == len(rows[0])
    json.dumps(s, allow_nan=False)


def test_kernel_settings_come_from_the_texture_command_and_its_config(small_clip, tmp_path):
    from chaosynth.cli.texture import TEXTURE_MODEL

    path, _ = small_clip
    res = _run("evaluate", path, "--methods", "kernel", "--length", "1.5", "--jobs", "1", "--json", "-q")
    kernel = json.loads(res.stdout)["methods"]["kernel"]
    for key, value in TEXTURE_MODEL.items():
        assert kernel[key] == value
    assert kernel["standardize"] == "none"
    cfg = tmp_path / "c.toml"
    cfg.write_text("[texture]\nneighbours = 3\n")
    res = _run(
        "--config", cfg, "evaluate", path, "--methods", "kernel", "--length", "1.5", "--jobs", "1", "--json", "-q"
    )
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["methods"]["kernel"]["neighbours"] == 3
