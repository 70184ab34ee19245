"""Oversized work is refused before it starts, with one line naming the option to change."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth import resources
from chaosynth.cli.main import main
from signals import tiny_sine_avi

SAMPLES = __import__("pathlib").Path(__file__).resolve().parents[2] / "samples"


def _one_line(r, *needles):
    assert r.exit_code == 1, r.output
    lines = r.stderr.strip().splitlines()
    assert lines and lines[-1].startswith("Error:"), r.stderr
    for n in needles:
        assert n in lines[-1], lines[-1]
    return lines[-1]


@pytest.fixture
def clip(tmp_path):
    return tiny_sine_avi(tmp_path / "c.avi")


@pytest.fixture
def one_gb(monkeypatch):
    monkeypatch.setattr(resources, "available_memory", lambda: 1024**3)


def test_texture_absurd_frames(clip, tmp_path):
    r = CliRunner().invoke(main, ["texture", str(clip), "-n", str(10**30), "-o", str(tmp_path / "o.avi")])
    _one_line(r, f"--frames {10**30}", "memory", "fit")
    assert not (tmp_path / "o.avi").exists()


def test_texture_frames_over_the_available_memory(clip, tmp_path, one_gb):
    # coherent (the default) holds little per frame: 20 million frames of 16x16 do not fit in 1 GB
    r = CliRunner().invoke(main, ["texture", str(clip), "-n", "20000000", "-j", "1", "-o", str(tmp_path / "o.avi")])
    err = _one_line(r, "--frames 20000000", "1 GB is available", "at most about")
    fit = int(err.split("at most about ")[1].split()[0])
    assert 1000 < fit < 20_000_000
    # what it says fits does fit the estimate
    need = resources.texture_memory(20, 16, 16, 1, fit, patch=None, workers=1, method="coherent")
    assert need <= 1024**3 < resources.texture_memory(20, 16, 16, 1, fit + 10, patch=None, workers=1, method="coherent")
    # the kernel method's estimate (per-patch workers) is its own
    r = CliRunner().invoke(
        main, ["texture", str(clip), "-n", "2000000", "-j", "1", "--method", "kernel", "-o", str(tmp_path / "o.avi")]
    )
    err = _one_line(r, "--frames 2000000", "1 GB is available", "at most about")
    fit = int(err.split("at most about ")[1].split()[0])
    assert resources.texture_memory(20, 16, 16, 1, fit, patch=25, workers=1) <= 1024**3


def test_small_runs_pass_the_check(clip, tmp_path, one_gb):
    r = CliRunner().invoke(main, ["texture", str(clip), "-n", "30", "-j", "1", "-q", "-o", str(tmp_path / "o.avi")])
    assert r.exit_code == 0, r.output


def test_series_steps_and_auto(tmp_path, one_gb):
    p = tmp_path / "s.csv"
    np.savetxt(p, np.sin(np.arange(20000) / 7.0)[:, None], delimiter=",")
    r = CliRunner().invoke(main, ["series", str(p), "-n", str(10**12), "-o", str(tmp_path / "o.csv")])
    _one_line(r, f"--steps {10**12}")
    r = CliRunner().invoke(main, ["series", str(p), "-n", "5", "--auto", "-o", str(tmp_path / "o.csv")])
    _one_line(r, "--auto", "20000 x 20000")
    assert not (tmp_path / "o.csv").exists()


def test_mocap_and_evaluate(tmp_path, clip):
    r = CliRunner().invoke(
        main, ["mocap", str(SAMPLES / "07_01.amc"), "-n", str(10**15), "-o", str(tmp_path / "o.amc")]
    )
    _one_line(r, f"--frames {10**15}")
    r = CliRunner().invoke(main, ["evaluate", str(clip), "--length", "1e30", "-q"])
    _one_line(r, "--length 1e+30")


def test_batch_clip_too_long_fails_alone(tmp_path, clip, one_gb):
    src = tmp_path / "in"
    src.mkdir()
    clip.rename(src / "a.avi")
    # the per-patch kernel method holds its forecasts per worker: 9000x a clip does not fit in 1 GB
    r = CliRunner().invoke(
        main,
        ["batch", str(src), "-o", str(tmp_path / "out"), "--frames-factor", "9000", "-j", "1", "--method", "kernel"],
    )
    assert r.exit_code == 1 and "a.avi: failed: --frames-factor 9000" in r.stdout, r.output


def test_jobs_above_the_core_count_are_capped(clip, tmp_path):
    from chaosynth.parallel import default_jobs

    r = CliRunner().invoke(main, ["texture", str(clip), "-n", "24", "-j", "1000", "-q", "-o", str(tmp_path / "o.avi")])
    assert r.exit_code == 0, r.output
    assert f"note: --jobs 1000 is more than the {default_jobs()} core(s) here; using {default_jobs()}" in r.stderr


def test_out_of_memory_names_the_real_cause(clip, tmp_path, monkeypatch):
    import chaosynth.texture.pipeline as pipeline

    def boom(*a, **k):
        raise MemoryError

    monkeypatch.setattr(pipeline, "synthesize_texture", boom)
    r = CliRunner().invoke(main, ["texture", str(clip), "-n", "30", "-j", "1", "-o", str(tmp_path / "o.avi")])
    _one_line(r, "out of memory", "--frames")
    assert "--patch" in r.stderr and not (tmp_path / "o.avi").exists()


def test_available_memory_follows_rlimit():
    import subprocess
    import sys

    code = (
        "import resource; from chaosynth.resources import available_memory, _vm_kb; "
        "resource.setrlimit(resource.RLIMIT_AS, (_vm_kb('VmSize') + 300 * 2**20, resource.RLIM_INFINITY)); "
        "print(available_memory())"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={**__import__("os").environ, "PYTHONPATH": str(SAMPLES.parent)},
    )
    assert 250 * 2**20 < int(out.stdout) <= 300 * 2**20
