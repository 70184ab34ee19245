"""--force never destroys a user's files: every command that writes refuses, and leaves them byte for byte."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main
from chaosynth.io.atomic import MARKER
from chaosynth.io.video import read_video, write_video

SAMPLES = Path(__file__).resolve().parents[2] / "samples"


def _snapshot(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _tiny_clip(path: Path) -> Path:
    t = np.arange(20)[:, None, None]
    y, x = np.mgrid[:12, :12]
    frames = (120 + 100 * np.sin(2 * np.pi * (t / 7.0 + x / 12.0 + y / 17.0))).astype(np.uint8)[..., None]
    write_video(path, frames, 10)
    return path


@pytest.fixture
def workdir(tmp_path):
    """A folder of the user's: a clip, a series, notes, and a subfolder of photos."""
    d = tmp_path / "mydata"
    d.mkdir()
    _tiny_clip(d / "clip.avi")
    np.savetxt(d / "sine.csv", np.sin(np.arange(200) / 5.0)[:, None], delimiter=",")
    (d / "notes.txt").write_bytes(b"do not lose me\n")
    (d / "photos").mkdir()
    (d / "photos" / "a.png").write_bytes(bytes(range(256)))
    return d


def _refused(args, folder, before, match, cwd=None, monkeypatch=None):
    """The command fails with a one-line error matching ``match`` (ours: exit 1, or click's: exit 2)."""
    if cwd is not None:
        monkeypatch.chdir(cwd)
    r = CliRunner().invoke(main, [str(a) for a in args])
    assert r.exit_code in (1, 2), r.output
    lines = r.stderr.strip().splitlines()
    if r.exit_code == 1:
        assert len(lines) == 1, r.stderr
    assert lines[-1].startswith("Error:") and re.search(match, lines[-1]), r.stderr
    assert _snapshot(folder) == before


def test_texture_into_a_folder_of_user_files(workdir, tmp_path):
    other = tmp_path / "other"
    shutil.copytree(workdir / "photos", other)
    before = _snapshot(other)
    _refused(["texture", workdir / "clip.avi", "-n", 30, "-o", other, "--force", "-q"], other, before, "did not write")


def test_texture_into_the_input_folder_or_dot(workdir, monkeypatch):
    before = _snapshot(workdir)
    clip = workdir / "clip.avi"
    _refused(["texture", clip, "-n", 30, "-o", workdir, "--force"], workdir, before, "holds the input")
    _refused(
        ["texture", "clip.avi", "-n", 30, "-o", ".", "--force"],
        workdir,
        before,
        "current folder",
        cwd=workdir,
        monkeypatch=monkeypatch,
    )
    _refused(
        ["texture", "clip.avi", "-n", 30, "-o", "photos", "--force"],
        workdir,
        before,
        "did not write",
        cwd=workdir,
        monkeypatch=monkeypatch,
    )
    # the input itself, and a folder named like a video
    _refused(["texture", clip, "-n", 30, "-o", clip, "--force"], workdir, before, "is the input")


def test_texture_single_file_output_onto_a_folder(workdir, tmp_path):
    dest = tmp_path / "out.avi"
    shutil.copytree(workdir / "photos", dest)  # a folder named out.avi: the output is a PNG folder by name
    before = _snapshot(dest)
    _refused(["texture", workdir / "clip.avi", "-n", 30, "-o", dest, "--force"], dest, before, "did not write")


def test_texture_replaces_its_own_png_folder(workdir, tmp_path):
    out = tmp_path / "frames"
    args = ["texture", workdir / "clip.avi", "-n", 24, "--patch", 6, "--overlap", 2, "-j", 1, "-q", "-o", out]
    r = CliRunner().invoke(main, [str(a) for a in args])
    assert r.exit_code == 0, r.output
    assert (out / MARKER).is_file() and read_video(out).n_frames == 24
    r = CliRunner().invoke(main, [str(a) for a in args])
    assert r.exit_code == 1 and "--force" in r.stderr
    r = CliRunner().invoke(main, [str(a) for a in args + ["--force"]])
    assert r.exit_code == 0, r.output
    assert read_video(out).n_frames == 24
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames", "mydata"]


def test_mocap_outputs_onto_the_inputs_folder(tmp_path, monkeypatch):
    d = tmp_path / "cmu"
    d.mkdir()
    shutil.copy(SAMPLES / "07.asf", d)
    shutil.copy(SAMPLES / "07_01.amc", d)
    before = _snapshot(d)
    amc = d / "07_01.amc"
    base = ["mocap", amc, "--asf", d / "07.asf", "-n", 400, "--force", "-q"]
    _refused(base + ["--render", d], d, before, "holds the input")
    _refused(base + ["--render", tmp_path], d, before, "holds the input")
    _refused(base + ["--bvh", d / "07.asf"], d, before, "is the input")
    _refused(base + ["-o", d / "07.asf"], d, before, "use the .amc")
    _refused(base + ["-o", amc], d, before, "is the input")
    (d / "x.bvh").mkdir()
    (d / "x.bvh" / "keep.txt").write_bytes(b"keep")
    before = _snapshot(d)
    _refused(base + ["--bvh", d / "x.bvh"], d, before, "is a (directory|folder)")
    _refused(base + ["--render", "."], d, before, "current folder", cwd=d, monkeypatch=monkeypatch)


def test_mocap_positions_output_onto_a_folder(workdir, tmp_path):
    dest = tmp_path / "pos.csv"
    dest.mkdir()
    (dest / "keep.txt").write_bytes(b"keep")
    before = _snapshot(dest)
    _refused(
        ["mocap", workdir / "sine.csv", "--positions", "-n", 300, "-o", dest, "--force"],
        dest,
        before,
        "is a (directory|folder)",
    )


def test_evaluate_report_onto_the_inputs_folder(workdir, monkeypatch):
    before = _snapshot(workdir)
    _refused(
        ["evaluate", workdir / "sine.csv", "--report", workdir, "--force", "-q"], workdir, before, "holds the input"
    )
    _refused(
        ["evaluate", workdir / "sine.csv", "--report", workdir / "photos", "--force", "-q"],
        workdir,
        before,
        "did not write",
    )
    _refused(
        ["evaluate", "sine.csv", "--report", ".", "--force", "-q"],
        workdir,
        before,
        "current folder",
        cwd=workdir,
        monkeypatch=monkeypatch,
    )


def test_series_and_analyze_outputs_onto_folders(workdir):
    before = _snapshot(workdir)
    inp = workdir / "sine.csv"
    _refused(["series", inp, "10", "-o", workdir / "photos", "--force"], workdir, before, "is a (directory|folder)")
    _refused(["series", inp, "10", "-o", workdir, "--force"], workdir, before, "holds the input|is a directory")
    _refused(["analyze", inp, "--plot", workdir / "photos", "--force"], workdir, before, "is a (directory|folder)")


def test_batch_output_onto_a_folder_of_user_files(workdir, tmp_path):
    src = tmp_path / "clips"
    src.mkdir()
    shutil.copy(workdir / "clip.avi", src / "a.avi")
    dst = tmp_path / "out"
    dst.mkdir()
    (dst / "a.synth.avi").mkdir()
    (dst / "a.synth.avi" / "keep.txt").write_bytes(b"mine")
    before = _snapshot(dst)
    r = CliRunner().invoke(main, ["batch", str(src), "-o", str(dst), "--force", "-j", "1"])
    assert r.exit_code == 1, r.output
    assert "a.avi: failed:" in r.stdout and "did not write" in r.stdout
    assert _snapshot(dst) == before
