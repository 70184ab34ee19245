"""Bad values get one clear line at parsing or reading: config files, non-finite numbers, odd inputs."""

from __future__ import annotations

import os

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main
from chaosynth.io.video import write_video
from signals import tiny_sine_avi


def _one_line(r, code, *needles):
    assert r.exit_code == code, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error:"), r.stderr
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def clip(tmp_path):
    return tiny_sine_avi(tmp_path / "c.avi", width=12)


CONFIGS = [
    ("[texture]\nneighbors = 3\n", "[texture] neighbors", "did you mean 'neighbours'"),
    ("[texture]\nneighbours = 3.7\n", "[texture] neighbours", "expected an integer"),
    ("[texture]\nbandwidth = 1e400\n", "[texture] bandwidth", "finite"),
    ("[texture]\nbandwidth = [0.5, 1]\n", "[texture] bandwidth", "a list"),
    ("[texture]\npatch = {size = 3}\n", "[texture] patch", "a table"),
    ("[texture]\npatch = 1\n", "[texture] patch", "range"),
    ("[texture]\nconsistent = 1\n", "[texture] consistent", "true or false"),
    ("[texture]\nkernel = 3\n", "[texture] kernel", "expected a string"),
    ("[texture]\nlocal_linaer = true\n", "[texture] local_linaer", "did you mean 'local-linear'"),
    ("[texture]\nwhatever = 2\n", "[texture] whatever", "no such option of texture"),
    ("[textur]\npatch = 3\n", "[textur]", "did you mean 'texture'"),
    ("[render]\npatch = 3\n", "[render]", "no such command"),
    ("[series.sub]\nx = 1\n", "[series] sub", "no such option"),
    ("[texture.patch]\nx = 1\n", "[texture] patch", "a table"),
    ("patch = 3\n", "top-level key 'patch'", "table"),
    ("[texture\n", "not valid TOML", "line 1"),
]


@pytest.mark.parametrize("text,where,why", CONFIGS)
def test_config_errors_name_file_table_and_key(clip, tmp_path, text, where, why):
    cfg = tmp_path / "my.toml"
    cfg.write_text(text)
    r = CliRunner().invoke(
        main, ["--config", str(cfg), "texture", str(clip), "-n", "30", "-j", "1", "-q", "-o", str(tmp_path / "o.avi")]
    )
    _one_line(r, 2, "my.toml", where, why)
    assert not (tmp_path / "o.avi").exists()


def test_good_config_values_are_used(clip, tmp_path):
    import json

    cfg = tmp_path / "ok.toml"
    cfg.write_text("[texture]\npatch = 6\noverlap = 2\nlocal-linear = false\nlag = 2\nbandwidth = 1\n")
    r = CliRunner().invoke(
        main,
        ["--config", str(cfg), "texture", str(clip), "-n", "24", "-j", "1", "--json", "-o", str(tmp_path / "o.avi")],
    )
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["patch"] == 6


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "1e30"])
def test_non_finite_numbers_are_refused_at_parsing(clip, tmp_path, value):
    out = tmp_path / "o.avi"
    r = CliRunner().invoke(main, ["texture", str(clip), "-n", "30", "--fps", value, "-o", str(out)])
    assert r.exit_code == 2 and "--fps" in r.stderr, r.output
    r = CliRunner().invoke(main, ["batch", str(tmp_path), "-o", str(tmp_path / "out"), "--frames-factor", value])
    assert r.exit_code == 2 and "--frames-factor" in r.stderr, r.output
    if value != "1e30":  # a finite --length is checked against the memory it needs (test_resources)
        r = CliRunner().invoke(main, ["evaluate", str(clip), "--length", value])
        assert r.exit_code == 2 and "--length" in r.stderr, r.output
    assert not out.exists() and not (tmp_path / "out").exists()


def test_analyze_constant_video(tmp_path):
    p = tmp_path / "still.avi"
    write_video(p, np.full((30, 16, 16, 3), 77, np.uint8), 10)
    r = CliRunner().invoke(main, ["analyze", str(p)])
    _one_line(r, 1, "still.avi", "constant", "no motion")
    r = CliRunner().invoke(main, ["analyze", str(p), "--json"])
    _one_line(r, 1, "constant")
    assert r.stdout == ""


def test_complex_npy_is_refused(tmp_path):
    p = tmp_path / "z.npy"
    np.save(p, np.exp(1j * np.arange(100) / 7.0))
    r = CliRunner().invoke(main, ["series", str(p), "-n", "5", "-o", str(tmp_path / "o.csv")])
    _one_line(r, 1, "z.npy", "complex")
    assert "ComplexWarning" not in r.output
    r = CliRunner().invoke(main, ["analyze", str(p)])
    _one_line(r, 1, "complex")


@pytest.mark.parametrize("kind", ["device", "fifo"])
def test_special_files_are_not_regular_files(tmp_path, kind):
    if kind == "device":
        path = "/dev/zero"
        if not os.path.exists(path):
            pytest.skip("no /dev/zero")
    else:
        path = str(tmp_path / "pipe.avi")
        os.mkfifo(path)
    for args in (
        ["texture", path, "-n", "30", "-o", str(tmp_path / "o.avi")],
        ["series", path, "-n", "5", "-o", str(tmp_path / "o.csv")],
        ["analyze", path],
        ["evaluate", path],
        ["mocap", path, "--asf", path, "-n", "40", "-o", str(tmp_path / "o.amc")],
    ):
        r = CliRunner().invoke(main, args)
        _one_line(r, 1, "not a regular file")
    assert sorted(p.name for p in tmp_path.iterdir()) == (["pipe.avi"] if kind == "fifo" else [])


def test_series_readers_print_no_stray_warnings(tmp_path, recwarn):
    import io

    from chaosynth.errors import InputError
    from chaosynth.io.series import read_series

    p = tmp_path / "odd.txt"
    p.write_text("1 2\n,\n3 4\n")  # lines of only a comma: numpy's parser warned "input contained no data"
    s = read_series(p)
    assert s.values.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    (tmp_path / "commas.txt").write_text(",\n,\n")
    with pytest.raises(InputError, match="commas.txt"):
        read_series(tmp_path / "commas.txt")
    buf = io.BytesIO()
    np.save(buf, np.zeros((30, 2)))
    data = buf.getvalue().replace(b"'descr'", b"'de\\:r'")  # found by fuzzing: an escape warning
    (tmp_path / "bad.npy").write_bytes(data)
    with pytest.raises(InputError, match="bad.npy"):
        read_series(tmp_path / "bad.npy")
    assert not [str(w.message) for w in recwarn.list]


def test_config_that_is_a_fifo_is_refused_not_read(clip, tmp_path):
    fifo = tmp_path / "cfg.toml"
    os.mkfifo(fifo)  # reading it would block for ever
    r = CliRunner().invoke(
        main, ["--config", str(fifo), "texture", str(clip), "-n", "30", "-q", "-o", str(tmp_path / "o.avi")]
    )
    _one_line(r, 2, "cfg.toml", "not a regular file")
    assert not (tmp_path / "o.avi").exists()
