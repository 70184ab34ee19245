"""``chaosynth batch``: every clip of a folder; done files skipped, a bad file fails alone."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main
from chaosynth.io.video import read_video, write_video

N = 16  # frames per input clip


SAMPLES = Path(__file__).resolve().parents[2] / "samples"


@pytest.fixture(scope="module")
def tree() -> np.ndarray:
    return read_video(SAMPLES / "tree.avi", gray=True, max_frames=N).frames


@pytest.fixture
def folder(tmp_path, tree) -> Path:
    d = tmp_path / "in"
    d.mkdir()
    write_video(d / "a.avi", tree[:, 60:90, 40:70], 15)
    write_video(d / "b.avi", tree[:, 150:180, 200:236], 15)
    good = (d / "a.avi").read_bytes()
    (d / "broken.avi").write_bytes(good[: len(good) // 3])  # truncated
    (d / "notes.txt").write_text("not a clip")
    return d


def run(*args):
    r = CliRunner().invoke(main, ["batch", *map(str, args)])
    return r


def status_lines(r):
    return {
        ln.split("] ", 1)[1].split(":", 1)[0]: ln.split(": ", 1)[1]
        for ln in r.stdout.splitlines()
        if ln.startswith("[")
    }


def test_bad_file_fails_alone_then_done_files_are_skipped(folder, tmp_path):
    out = tmp_path / "out"
    r = run(folder, "-o", out, "--frames-factor", "2", "-j", "1", "-q")
    assert r.exit_code == 1, r.output
    st = status_lines(r)
    assert set(st) == {"a.avi", "b.avi", "broken.avi"}  # --pattern *.avi leaves notes.txt out
    assert st["a.avi"].startswith("done") and st["b.avi"].startswith("done")
    assert st["broken.avi"].startswith("failed: ") and len(st["broken.avi"]) > len("failed: ")
    assert r.stdout.splitlines()[-1] == "3 files: 2 done, 0 skipped, 1 failed"
    assert sorted(p.name for p in out.iterdir()) == ["a.synth.avi", "b.synth.avi"]  # nothing partial
    a = read_video(out / "a.synth.avi").frames
    assert a.shape == (2 * N, 30, 30, 1)
    assert np.array_equal(a[:N], read_video(folder / "a.avi").frames)

    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    r = run(folder, "-o", out, "--frames-factor", "2", "-j", "1", "-q")
    assert r.exit_code == 1
    st = status_lines(r)
    assert st["a.avi"].startswith("skipped") and st["b.avi"].startswith("skipped")
    assert st["broken.avi"].startswith("failed")
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before

    (folder / "broken.avi").unlink()
    r = run(folder, "-o", out, "--frames-factor", "2", "-q")
    assert r.exit_code == 0, r.output
    assert r.stdout.splitlines()[-1] == "2 files: 0 done, 2 skipped, 0 failed"


def test_force_redoes_and_json_is_one_object(folder, tmp_path):
    out = tmp_path / "out"
    (folder / "broken.avi").unlink()
    r = run(folder, "-o", out, "--frames-factor", "1.5", "-j", "2", "-q")
    assert r.exit_code == 0, r.output
    first = read_video(out / "b.synth.avi").frames
    assert first.shape[0] == 24
    mtime = (out / "b.synth.avi").stat().st_mtime_ns
    r = run(folder, "-o", out, "--frames-factor", "1.5", "-j", "1", "--force", "--json", "-q")
    assert r.exit_code == 0, r.output
    obj = json.loads(r.stdout)
    assert obj["counts"] == {"done": 2, "skipped": 0, "failed": 0}
    assert [f["status"] for f in obj["files"]] == ["done", "done"]
    assert obj["files"][1]["output_frames"] == 24 and obj["files"][1]["method"] == "coherent"
    assert obj["files"][1]["patches"] >= 4
    assert (out / "b.synth.avi").stat().st_mtime_ns != mtime
    # same bytes whichever executor ran it (-j 2 first, serial now)
    assert np.array_equal(read_video(out / "b.synth.avi").frames, first)


def test_batch_output_is_the_texture_output(folder, tmp_path):
    (folder / "broken.avi").unlink()
    out = tmp_path / "out"
    assert run(folder, "-o", out, "--pattern", "a.*", "--frames-factor", "2", "-j", "1", "-q").exit_code == 0
    single = tmp_path / "single.avi"
    r = CliRunner().invoke(
        main, ["texture", str(folder / "a.avi"), "--frames", str(2 * N), "-o", str(single), "-j", "1", "-q"]
    )
    assert r.exit_code == 0, r.output
    assert np.array_equal(read_video(out / "a.synth.avi").frames, read_video(single).frames)


def test_json_reports_failure_reason(folder, tmp_path):
    r = run(folder, "-o", tmp_path / "out", "--pattern", "broken.avi", "--json", "-q")
    assert r.exit_code == 1
    obj = json.loads(r.stdout)
    (f,) = obj["files"]
    assert f["status"] == "failed" and f["reason"] and "\n" not in f["reason"]
    assert obj["counts"]["failed"] == 1


def test_usage_errors_are_one_line(folder, tmp_path):
    r = run(folder, "-o", tmp_path / "out", "--pattern", "*.mkv")
    assert r.exit_code == 1 and r.output.strip().startswith("Error:") and "nothing matches" in r.output
    r = run(tmp_path / "missing", "-o", tmp_path / "out")
    assert r.exit_code == 1 and r.output.strip().startswith("Error:")


def test_worker_pool_started_only_for_the_method_that_uses_it(folder, tmp_path, executors_started):
    started = executors_started
    (folder / "broken.avi").unlink()
    r = run(folder, "-o", tmp_path / "c", "--pattern", "*.avi", "--jobs", 2, "-q")
    assert r.exit_code == 0, r.output
    assert started == []  # coherent: in this process, clip after clip
    made = sorted(p.name for p in (tmp_path / "c").iterdir() if not p.name.startswith("."))
    assert made == ["a.synth.avi", "b.synth.avi"]
    r = run(folder, "-o", tmp_path / "k", "--pattern", "*.avi", "--jobs", 2, "--method", "kernel", "-q")
    assert r.exit_code == 0, r.output
    assert started == [2]  # one pool, shared by the clips
