"""Reading and writing series files (chaosynth.io.series): every format, its header rule and its errors."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.errors import InputError, ParameterError
from chaosynth.io.series import read_series, write_series


@pytest.fixture
def table():
    t = np.arange(50)
    return np.column_stack([np.sin(2 * np.pi * t / 7), 0.5 * t - 3.25, np.full(50, 1e-7)])


@pytest.mark.parametrize("ext", [".csv", ".txt", ".npy"])
def test_round_trip_keeps_values_and_names(tmp_path, table, ext):
    p = tmp_path / f"s{ext}"
    write_series(p, table, ["a", "b", "c"])
    s = read_series(p)
    assert s.values.shape == (50, 3) and s.values.dtype == np.float64
    if ext == ".npy":
        assert np.array_equal(s.values, table) and s.names == ["x0", "x1", "x2"] and not s.has_header
    else:  # text keeps 10 significant digits (%.10g)
        np.testing.assert_allclose(s.values, table, rtol=1e-9, atol=0)
        assert s.names == ["a", "b", "c"] and s.has_header


def test_text_formats_header_rule_and_comments(tmp_path):
    (tmp_path / "h.csv").write_text("time,value\n0,1.5\n1,2.5\n2,-3e2\n")
    s = read_series(tmp_path / "h.csv")
    assert s.names == ["time", "value"] and s.values.tolist() == [[0, 1.5], [1, 2.5], [2, -300.0]]
    (tmp_path / "n.dat").write_text("# a comment first\n\n1 2\n3\t4\n# and one inside\n5 6\n")
    s = read_series(tmp_path / "n.dat")
    assert s.names == ["x0", "x1"] and not s.has_header and s.values.tolist() == [[1, 2], [3, 4], [5, 6]]
    (tmp_path / "q.csv").write_text('"x, quoted",y\n1,2\n3,4\n')  # quotes: the exact parser
    s = read_series(tmp_path / "q.csv")
    assert s.names == ["x, quoted", "y"] and s.values.tolist() == [[1, 2], [3, 4]]
    one = tmp_path / "one.npy"
    np.save(one, np.arange(5.0))  # 1-D: one channel
    assert read_series(one).values.shape == (5, 1)


def test_fast_and_exact_parsers_agree(tmp_path, rng):
    x = rng.standard_normal((200, 2)) * 10.0 ** rng.integers(-5, 5, (200, 2))
    lines = [f"{float(a)!r},{float(b)!r}" for a, b in x]  # shortest round-trip text
    (tmp_path / "fast.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "exact.csv").write_text('"p","q"\n' + "\n".join(lines) + "\n")  # a quote sends it to the exact parser
    fast, exact = read_series(tmp_path / "fast.csv"), read_series(tmp_path / "exact.csv")
    assert np.array_equal(fast.values, x) and np.array_equal(exact.values, x)


@pytest.mark.parametrize(
    ("name", "text", "needle"),
    [
        ("ragged.txt", "1 2\n3 4\n5\n", "line 3: expected 2 values, got 1"),
        ("word.csv", "a,b\n1,2\n3,oops\n", "line 3: 'oops' in b is not a number"),
        ("nan.txt", "1 2\n3 nan\n", "NaN or infinite value at row 2, column x1"),
        ("empty.txt", "# nothing\n\n", "no data rows"),
        ("head.csv", "a,b\n", "has a header but no data rows"),
    ],
)
def test_bad_text_names_the_line(tmp_path, name, text, needle):
    (tmp_path / name).write_text(text)
    with pytest.raises(InputError, match=needle):
        read_series(tmp_path / name)


def test_bad_npy_and_missing_files(tmp_path):
    (tmp_path / "junk.npy").write_bytes(b"not an array")
    with pytest.raises(InputError, match="not a readable .npy"):
        read_series(tmp_path / "junk.npy")
    np.save(tmp_path / "c.npy", np.ones(4, dtype=complex))
    with pytest.raises(InputError, match="complex"):
        read_series(tmp_path / "c.npy")
    np.save(tmp_path / "cube.npy", np.ones((2, 2, 2)))
    with pytest.raises(InputError, match=r"\(T,\) or \(T, C\)"):
        read_series(tmp_path / "cube.npy")
    with pytest.raises(InputError):
        read_series(tmp_path / "absent.csv")


def test_write_refuses_bad_shapes_and_extensions(tmp_path, table):
    with pytest.raises(ParameterError, match="shape"):
        write_series(tmp_path / "v.csv", table[:, 0])
    with pytest.raises(ParameterError, match="extension"):
        write_series(tmp_path / "v.json", table)
    write_series(tmp_path / "plain.csv", table, ["a", "b", "c"], header=False)
    assert not read_series(tmp_path / "plain.csv").has_header
