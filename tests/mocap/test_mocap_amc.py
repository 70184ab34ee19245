"""AMC reader and writer: real CMU files, CRLF, round trip, malformed input, speed."""

from __future__ import annotations

import time

import numpy as np
import pytest

from chaosynth.errors import InputError, ParameterError
from chaosynth.mocap.amc import Motion, parse_amc, read_amc, write_amc
from chaosynth.mocap.asf import read_asf

SHARED_TRIALS = [("02.asf", "02_01.amc", 343), ("07.asf", "07_01.amc", 316),
                 ("07.asf", "07_02.amc", 329), ("07.asf", "07_09.amc", 306)]  # fmt: skip


def test_bundled_walk(walk07, skel07):
    m = walk07
    assert m.values.shape == (316, 62)
    assert m.values.dtype == np.float64
    assert m.header == ("#!OML:ASF H:\\Terrain\\Patient Classification 1\\Walking\\liu\\liu.ASF",
                        ":FULLY-SPECIFIED", ":DEGREES")  # fmt: skip
    assert m.bone_order[:3] == ("root", "lowerback", "upperback") and len(m.bone_order) == 29
    assert m.bone_order[-1] == "ltoes"
    np.testing.assert_array_equal(m.frame_numbers, np.arange(1, 317))
    assert m.fps == 120.0
    names = skel07.channel_names()
    # first frame, as printed in the file
    np.testing.assert_array_equal(m.values[0, :6], [8.87208, 15.7511, -31.7081, 5.5217, 4.9122, 3.70117])
    assert m.values[0, names.index("lfemur.rz")] == -22.1071
    assert m.values[1, names.index("ltoes.rx")] == -20.0947


def test_parse_is_fast(samples, skel07):
    read_amc(samples / "07_01.amc", skel07)  # warm up
    t0 = time.perf_counter()
    read_amc(samples / "07_01.amc", skel07)
    assert time.perf_counter() - t0 < 0.2


def test_crlf_identical(samples, skel07, walk07, tmp_path):
    crlf = tmp_path / "07_01.amc"
    crlf.write_bytes((samples / "07_01.amc").read_bytes().replace(b"\n", b"\r\n"))
    m = read_amc(crlf, skel07)
    np.testing.assert_array_equal(m.values, walk07.values)
    assert m.header == walk07.header and m.bone_order == walk07.bone_order


@pytest.mark.parametrize("asf, amc, frames", SHARED_TRIALS)
def test_shared_trials_parse(shared_data, asf, amc, frames):
    folder = shared_data / "cmu-mocap-asf-amc"
    m = read_amc(folder / amc, read_asf(folder / asf))
    assert m.values.shape == (frames, 62)
    assert np.all(np.isfinite(m.values))


def test_round_trip(walk07, skel07, tmp_path):
    out = tmp_path / "copy.amc"
    write_amc(out, walk07)
    raw = out.read_bytes()
    assert b"\r" not in raw
    back = read_amc(out, skel07)
    assert back.header == walk07.header
    assert back.bone_order == walk07.bone_order
    np.testing.assert_array_equal(back.frame_numbers, walk07.frame_numbers)
    assert np.abs(back.values - walk07.values).max() <= 5e-7 + 1e-12
    # the numbers of the file are reproduced to its own precision
    line = raw.decode().split("\n")[4]
    assert line == "root 8.87208 15.7511 -31.7081 5.5217 4.9122 3.70117"
    # writing what was read back is a fixed point
    out2 = tmp_path / "copy2.amc"
    write_amc(out2, back)
    assert out2.read_bytes() == raw
    assert not list(tmp_path.glob(".*tmp*"))


def test_writer_keeps_file_bone_order(skel07, walk07, tmp_path):
    order = ("root",) + tuple(reversed(walk07.bone_order[1:]))
    m = Motion(skel07, walk07.values[:3], order, walk07.header, None, 120.0)
    out = tmp_path / "rev.amc"
    write_amc(out, m)
    lines = out.read_text().split("\n")
    assert lines[3] == "1" and lines[4].startswith("root ") and lines[5].startswith("ltoes ")
    back = read_amc(out, skel07)
    assert back.bone_order == order
    np.testing.assert_allclose(back.values, walk07.values[:3], atol=5e-7)


def test_write_refuses_nan(skel07, walk07, tmp_path):
    v = walk07.values[:2].copy()
    v[1, 7] = np.nan
    with pytest.raises(ParameterError, match="NaN"):
        write_amc(tmp_path / "nan.amc", walk07.with_values(v))
    assert not (tmp_path / "nan.amc").exists()


def test_motion_checks_shape(skel07):
    with pytest.raises(ParameterError, match=r"\(T, 62\)"):
        Motion(skel07, np.zeros((5, 61)))


def _sample_text(samples, n_frames=3):
    lines = (samples / "07_01.amc").read_text().split("\n")
    return "\n".join(lines[: 3 + 30 * n_frames]) + "\n"


def test_short_text_parses(samples, skel07):
    m = parse_amc(_sample_text(samples), skel07, name="short.amc")
    assert m.values.shape == (3, 62)


@pytest.mark.parametrize(
    "lineno, new, words",
    [
        (10, "lfoo 1 2 3", "bone 'lfoo' is not in the skeleton 07.asf"),
        (5, "root 8.87208 15.7511 -31.7081 5.5217 4.9122", "bone 'root' has 5 values, expected 6"),
        (26, "rfemur -38.858 0.527314", "bone 'rfemur' has 2 values, expected 3"),
        (27, "rtibia abc", "value 'abc' of bone 'rtibia' is not a number"),
        (36, "upperback -1.15479 nan 2.59399", "NaN or infinite"),
        (37, "lowerback 1 2 3", "bone 'lowerback' appears twice in frame 2"),
    ],
)
def test_malformed_lines(samples, skel07, lineno, new, words):
    lines = _sample_text(samples).split("\n")
    lines[lineno - 1] = new
    with pytest.raises(InputError) as info:
        parse_amc("\n".join(lines), skel07, name="07_01.amc")
    msg = str(info.value)
    assert msg.startswith(f"07_01.amc line {lineno}: "), msg
    assert words in msg


def test_truncated_frame(samples, skel07, tmp_path):
    lines = _sample_text(samples).split("\n")
    bad = tmp_path / "trunc.amc"
    bad.write_text("\n".join(lines[:-6]) + "\n")  # last frame loses its last 5 bones
    with pytest.raises(InputError) as info:
        read_amc(bad, skel07)
    msg = str(info.value)
    assert msg.startswith("trunc.amc line 64: frame 3 lacks bone(s) "), msg
    assert "'ltoes'" in msg and "'lfemur'" in msg


def test_missing_bone_mid_file(samples, skel07):
    lines = _sample_text(samples).split("\n")
    del lines[40]  # a bone of frame 2
    with pytest.raises(InputError, match=r"^x\.amc line 34: frame 2 lacks bone\(s\) "):
        parse_amc("\n".join(lines), skel07, name="x.amc")


def test_no_frames(skel07):
    with pytest.raises(InputError, match=r"^empty\.amc line 3: no frames"):
        parse_amc(":FULLY-SPECIFIED\n:DEGREES\n", skel07, name="empty.amc")


def test_bone_line_before_first_frame(skel07):
    with pytest.raises(InputError, match=r"^x\.amc line 2: expected a frame number"):
        parse_amc(":DEGREES\nroot 1 2 3 4 5 6\n", skel07, name="x.amc")


def test_radians_header(samples, skel07, walk07, tmp_path):
    m = Motion(skel07, walk07.values[:4], walk07.bone_order, (":FULLY-SPECIFIED", ":RADIANS"))
    out = tmp_path / "rad.amc"
    write_amc(out, m, decimals=9)
    root = out.read_text().split("\n")[3]
    assert root.split()[4] == f"{np.deg2rad(walk07.values[0, 3]):.9f}".rstrip("0")
    back = read_amc(out, skel07)
    np.testing.assert_allclose(back.values, walk07.values[:4], atol=1e-6)


@pytest.mark.parametrize(
    "numbers, lineno, words",
    [
        ((1, 3, 2), 34, "frame number 3 follows frame 1: frame 2 missing"),
        ((1, 5, 6), 34, "frame number 5 follows frame 1: frames 2-4 missing"),
        ((1, 2, 2), 64, "frame number 2 appears twice (first at line 34)"),
        ((2, 3, 1), 64, "frame number 1 is out of order (it follows frame 3)"),
    ],
)
def test_frame_numbers_must_be_consecutive(samples, skel07, numbers, lineno, words):
    lines = _sample_text(samples).split("\n")
    for k, n in enumerate(numbers):
        assert lines[3 + 30 * k] == str(k + 1)
        lines[3 + 30 * k] = str(n)
    with pytest.raises(InputError) as info:
        parse_amc("\n".join(lines), skel07, name="x.amc")
    assert str(info.value).startswith(f"x.amc line {lineno}: {words}"), str(info.value)


def test_frames_may_start_at_any_number(samples, skel07):
    lines = _sample_text(samples).split("\n")
    for k in range(3):
        lines[3 + 30 * k] = str(k + 10)
    m = parse_amc("\n".join(lines), skel07)
    np.testing.assert_array_equal(m.frame_numbers, [10, 11, 12])
    assert np.array_equal(m.with_values(np.vstack([m.values, m.values[:1]])).frame_numbers, [10, 11, 12, 13])


def test_verbatim_frames_written_back_as_read(samples, skel07, tmp_path):
    """Unchanged frames are written from the text they were read from; changed ones are formatted."""
    text = _sample_text(samples)
    m = parse_amc(text, skel07)
    vals = m.values.copy()
    vals[2, 0] += 1.0
    out = m.with_values(np.vstack([vals, vals[-1:]]), keep=3)
    assert len(out.verbatim) == 2  # frame 3 changed: formatted from the values
    write_amc(tmp_path / "o.amc", out)
    lines = (tmp_path / "o.amc").read_text().split("\n")
    src = text.split("\n")
    assert lines[:63] == src[:63]  # header and frames 1-2, byte for byte (e.g. '-2.43511e-015')
    assert lines[63] == "3" and lines[64].split()[1] == f"{m.values[2, 0] + 1:.6f}".rstrip("0")
    # a frame whose values were changed in place after reading is formatted, not copied
    m2 = parse_amc(text, skel07)
    m2.values[0, 0] = 99.0
    write_amc(tmp_path / "p.amc", m2)
    assert (tmp_path / "p.amc").read_text().split("\n")[4].startswith("root 99 ")
