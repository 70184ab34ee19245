"""``chaosynth texture`` end to end on a crop of the bundled real clip, and every bad-input case."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main
from chaosynth.io.video import read_video, write_video
from signals import packet_offsets


@pytest.fixture(scope="module")
def tree_frames():
    from pathlib import Path

    clip = read_video(Path(__file__).resolve().parents[2] / "samples" / "tree.avi")
    return clip.frames[:40, 100:140, 150:190]  # 40 frames of 40x40 colour foliage


@pytest.fixture
def clip(tmp_path, tree_frames):
    p = tmp_path / "tree_crop.avi"
    write_video(p, tree_frames, 15)
    return p


@pytest.fixture
def gray_clip(tmp_path, tree_frames):
    import cv2

    g = np.stack([cv2.cvtColor(f, cv2.COLOR_RGB2GRAY) for f in tree_frames])[..., None]
    p = tmp_path / "tree_gray.avi"
    write_video(p, g, 15)
    return p


def run(args):
    return CliRunner().invoke(main, ["texture", *map(str, args)])


def test_grey_end_to_end(gray_clip, tmp_path):
    out = tmp_path / "out.avi"
    r = run([gray_clip, "--frames", 70, "-o", out, "--json", "--jobs", 1, "--patch", 16, "--overlap", 4])
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    assert summary["output_frames"] == 70 and summary["synthesized_frames"] == 30
    src = read_video(gray_clip).frames
    res = read_video(out).frames
    assert res.shape == (70, 40, 40, 1)
    np.testing.assert_array_equal(res[:40], src)  # the input is kept unchanged (lossless output)
    synth = res[40:].astype(float)
    # it moves, and stays in the source's range of motion
    assert synth.std(axis=0).mean() > 0.5 * src.astype(float).std(axis=0).mean()
    assert abs(synth.mean() - src.mean()) < 0.5 * src.astype(float).std(axis=0).mean()


def test_colour_in_colour_out_and_gray_flag(clip, tmp_path):
    out = tmp_path / "c.mkv"
    r = run([clip, "--frames", 50, "-o", out, "--jobs", 1, "-q"])
    assert r.exit_code == 0, r.output
    assert read_video(out).frames.shape == (50, 40, 40, 3)
    out2 = tmp_path / "g.avi"
    r = run([clip, "--frames", 50, "-o", out2, "--jobs", 1, "-q", "--gray", "--continuation-only"])
    assert r.exit_code == 0, r.output
    assert read_video(out2).frames.shape == (10, 40, 40, 1)


def test_serial_equals_pool_and_is_deterministic(gray_clip, tmp_path):
    outs = []
    for i, jobs in enumerate([1, 2, 2]):
        out = tmp_path / f"o{i}.avi"
        r = run([gray_clip, "--frames", 60, "-o", out, "--jobs", jobs, "-q", "--patch", 16, "--overlap", 4])
        assert r.exit_code == 0, r.output
        outs.append(read_video(out).frames)
    np.testing.assert_array_equal(outs[0], outs[1])
    np.testing.assert_array_equal(outs[1], outs[2])


def test_default_output_name_png_folder_and_mp4(gray_clip, tmp_path):
    r = run([gray_clip, "--frames", 45, "--jobs", 1, "-q"])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "tree_gray.synth.avi").is_file()
    folder = tmp_path / "frames"
    r = run([gray_clip, "--frames", 45, "--jobs", 1, "-q", "-o", folder])
    assert r.exit_code == 0, r.output
    assert len(list(folder.glob("*.png"))) == 45
    r = run([folder, "--frames", 50, "--jobs", 1, "-q", "-o", tmp_path / "from_png.mp4"])
    assert r.exit_code == 0, r.output
    assert read_video(tmp_path / "from_png.mp4").n_frames == 50


def test_constant_border_survives(tmp_path, tree_frames):
    import cv2

    g = np.stack([cv2.cvtColor(f, cv2.COLOR_RGB2GRAY) for f in tree_frames])[..., None].copy()
    g[:, :6] = 0  # a black band, constant in time
    p = tmp_path / "border.avi"
    write_video(p, g, 15)
    out = tmp_path / "o.avi"
    r = run([p, "--frames", 55, "-o", out, "--jobs", 1, "-q", "--patch", 16, "--overlap", 4])
    assert r.exit_code == 0, r.output
    res = read_video(out).frames
    assert np.all(res[:, :6] == 0)


def _one_line_error(r, text):
    assert r.exit_code == 1, r.output
    assert r.output.startswith("Error: ") and text in r.output
    assert len(r.output.strip().splitlines()) == 1 and "Traceback" not in r.output


@pytest.mark.parametrize("kind", ["text", "truncated", "one_frame", "short"])
def test_bad_clips(kind, tmp_path, gray_clip, tree_frames):
    p = tmp_path / f"bad_{kind}.avi"
    if kind == "text":
        p.write_text("this is not a video\n")
        expect = "bad_text.avi"
    elif kind == "truncated":
        data = gray_clip.read_bytes()
        p.write_bytes(data[: len(data) // 2])
        expect = "bad_truncated.avi"
    elif kind == "one_frame":
        write_video(p, tree_frames[:1], 15)
        expect = "frame"
    else:
        write_video(p, tree_frames[:5], 15)
        expect = "too short"
    out = tmp_path / "out.avi"
    _one_line_error(run([p, "--frames", 80, "-o", out, "--jobs", 1]), expect)
    assert not out.exists()


def test_bad_requests(gray_clip, tmp_path):
    out = tmp_path / "o.avi"
    _one_line_error(run([gray_clip, "--frames", 20, "-o", out]), "shorter than")
    assert not out.exists()
    out.write_bytes(b"precious")
    _one_line_error(run([gray_clip, "--frames", 50, "-o", out]), "--force")
    assert out.read_bytes() == b"precious"
    before = gray_clip.read_bytes()
    _one_line_error(run([gray_clip, "--frames", 50, "-o", gray_clip, "--force"]), "input")
    assert gray_clip.read_bytes() == before
    _one_line_error(run([tmp_path / "missing.avi", "--frames", 50, "-o", tmp_path / "m.avi"]), "missing.avi")
    _one_line_error(run([gray_clip, "--frames", 50, "-o", tmp_path / "x.xyz", "--jobs", 1]), "extension")
    assert not (tmp_path / "x.xyz").exists()


def test_config_presets_load(gray_clip, tmp_path):
    from pathlib import Path

    configs = Path(__file__).resolve().parents[2] / "configs"
    for name in ("default.toml", "paper.toml", "fast.toml"):
        out = tmp_path / f"{name}.avi"
        r = CliRunner().invoke(
            main,
            [
                "--config",
                str(configs / name),
                "texture",
                str(gray_clip),
                "--frames",
                "45",
                "-o",
                str(out),
                "--jobs",
                "1",
                "--json",
            ],
        )
        assert r.exit_code == 0, (name, r.output)
        summary = json.loads(r.stdout)
        assert summary["method"] == ("kernel" if name == "paper.toml" else "coherent")
        if name == "paper.toml":
            assert summary["overlap"] == 0
        if name == "fast.toml":
            assert summary["patch"] == 32


def test_bad_config_is_a_usage_error(gray_clip, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("overlap = 3\n")
    r = CliRunner().invoke(main, ["--config", str(bad), "texture", str(gray_clip), "--frames", "45"])
    assert r.exit_code == 2 and "table" in r.output


def test_default_is_coherent_and_kernel_is_reachable(gray_clip, tmp_path):
    from chaosynth.io.video import read_video

    out = tmp_path / "c.avi"
    r = CliRunner().invoke(main, ["texture", str(gray_clip), "--frames", "45", "-o", str(out), "--json"])
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    assert summary["method"] == "coherent" and summary["patch"] >= 24 and summary["synthesized_frames"] > 0
    src = read_video(gray_clip).frames
    res = read_video(out).frames
    assert res.shape[0] == 45 and (res[: src.shape[0]] == src[:45]).all()  # the input part is the input
    out2 = tmp_path / "k.avi"
    r = CliRunner().invoke(
        main,
        ["texture", str(gray_clip), "--frames", "45", "-o", str(out2), "--json", "--method", "kernel", "--jobs", "1"],
    )
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["method"] == "kernel" and json.loads(r.stdout)["patch"] == 25


def test_worker_pool_started_only_for_the_method_that_uses_it(gray_clip, tmp_path, executors_started):
    started = executors_started
    common = ["--frames", 46, "--jobs", 2, "--patch", 16, "--overlap", 4, "-q"]
    assert run([gray_clip, *common, "-o", tmp_path / "c.avi"]).exit_code == 0  # coherent: in this process
    assert started == []
    r = run([gray_clip, *common, "--method", "kernel", "-o", tmp_path / "k.avi"])
    assert r.exit_code == 0, r.output
    assert started == [2]


def test_last_frame_lost_is_a_note(tmp_path, tree_frames):
    # a clip whose last frame does not decode is extended from the frames that do, with a note on stderr
    full = tmp_path / "full.mkv"
    write_video(full, tree_frames, 15)
    short = tmp_path / "short.mkv"
    short.write_bytes(full.read_bytes()[: packet_offsets(full)[-1] + 16])  # into the last frame's data
    out = tmp_path / "out.mkv"
    r = CliRunner().invoke(main, ["texture", str(short), "--frames", 60, "-o", str(out), "--json"])
    assert r.exit_code == 0, r.output
    assert "note: short.mkv: its last frame does not decode" in r.stderr
    summary = json.loads(r.stdout)
    assert summary["output_frames"] == 60 and len(summary["input_notes"]) == 1
    assert "last frame does not decode" in summary["input_notes"][0]
    assert np.array_equal(read_video(out).frames[:39], tree_frames[:39])
    q = CliRunner().invoke(main, ["texture", str(short), "--frames", 60, "-o", str(out), "--force", "-q"])
    assert q.exit_code == 0 and q.stderr == ""
