"""Fuzzing every reader of files a user gives (series, NPY, TOML config, video containers, PNG folders).

Each mutated or made-up input must either be read or refused with the
project's one-line error (a ChaosynthError; for --config a click usage error):
never another exception, never a hang (a per-example deadline).

CI runs a few dozen examples per reader (the whole file well under 60 s);
``make fuzz`` sets CHAOSYNTH_FUZZ_EXAMPLES for many more, and
CHAOSYNTH_FUZZ_REPORT=FILE to write the count of examples and outcomes by kind.
"""

from __future__ import annotations

import collections
import io
import json
import os
import tempfile
from datetime import timedelta
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from chaosynth.errors import ChaosynthError

EXAMPLES = int(os.environ.get("CHAOSYNTH_FUZZ_EXAMPLES", "25"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=timedelta(seconds=5),
    derandomize="CHAOSYNTH_FUZZ_EXAMPLES" not in os.environ,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    database=None,
)
OUTCOMES: collections.Counter = collections.Counter()


@pytest.fixture(scope="module", autouse=True)
def _report():
    yield
    path = os.environ.get("CHAOSYNTH_FUZZ_REPORT")
    if path:
        with open(path, "a", encoding="utf-8") as fh:
            fh.write(json.dumps({f"{k[0]}:{k[1]}": v for k, v in sorted(OUTCOMES.items())}) + "\n")


def _outcome(kind: str, fn):
    """Run ``fn``; a ChaosynthError counts as a refusal, anything else (or any warning) is a failure."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = fn()
        except ChaosynthError as exc:
            msg = str(exc)
            assert msg and "\n" not in msg and "Traceback" not in msg, msg
            OUTCOMES[(kind, "refused")] += 1
            out = None
        else:
            OUTCOMES[(kind, "read")] += 1
    # a warning would reach the user's terminal as a raw extra line
    assert not caught, [str(w.message) for w in caught]
    return out


def _write(data: bytes, name: str) -> Path:
    d = Path(tempfile.mkdtemp(prefix="chaosynth-fuzz-"))
    p = d / name
    p.write_bytes(data)
    return p


def _cleanup(p: Path) -> None:
    import shutil

    shutil.rmtree(p.parent if p.is_file() else p, ignore_errors=True)


# --------------------------------------------------------------------------- mutations


def _mutations(base: bytes):
    """Truncations, byte flips, overwritten runs and spliced-in junk of ``base``."""
    n = len(base)
    trunc = st.integers(0, n).map(lambda k: base[:k])
    flips = st.lists(st.tuples(st.integers(0, n - 1), st.integers(1, 255)), min_size=1, max_size=8).map(
        lambda fl: bytes(_flip(base, fl))
    )
    header = st.tuples(st.integers(0, min(n - 1, 300)), st.binary(min_size=1, max_size=16)).map(
        lambda t: base[: t[0]] + t[1] + base[t[0] + len(t[1]) :]
    )
    splice = st.tuples(st.integers(0, n), st.binary(max_size=64)).map(lambda t: base[: t[0]] + t[1] + base[t[0] :])
    return st.one_of(trunc, flips, header, splice)


def _flip(base: bytes, flips) -> bytearray:
    b = bytearray(base)
    for i, x in flips:
        b[i] ^= x
    return b


# --------------------------------------------------------------------------- series: CSV and text

_token = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64).map(repr),
    st.integers(-(10**20), 10**20).map(str),
    st.sampled_from(
        [
            "",
            " ",
            "nan",
            "inf",
            "-inf",
            "1e400",
            "1_000",
            "0x10",
            "a",
            "x.y",
            '"1.5"',
            "1,5",
            "\t",
            "#",
            "1e",
            "+",
            "--1",
            "１",
            "1.5 ",
            " 2",
        ]
    ),
    st.text(max_size=6),
)
_table = st.lists(st.lists(_token, min_size=1, max_size=4), min_size=0, max_size=12)


@FUZZ
@given(
    rows=_table,
    header=st.booleans(),
    sep=st.sampled_from([",", " ", "\t", ";"]),
    ext=st.sampled_from([".csv", ".txt", ".dat"]),
)
def test_series_text_tables(rows, header, sep, ext):
    from chaosynth.io.series import read_series

    lines = ([sep.join(["a", "b", "c"][: len(rows[0])])] if header and rows else []) + [sep.join(r) for r in rows]
    p = _write("\n".join(lines).encode("utf-8", "surrogatepass"), "s" + ext)
    try:
        s = _outcome("series-text", lambda: read_series(p))
        if s is not None:
            assert s.values.dtype == np.float64 and s.values.ndim == 2 and np.isfinite(s.values).all()
            assert len(s.names) == s.values.shape[1]
    finally:
        _cleanup(p)


@FUZZ
@given(data=st.binary(max_size=400), ext=st.sampled_from([".csv", ".txt"]))
def test_series_random_bytes(data, ext):
    from chaosynth.io.series import read_series

    p = _write(data, "r" + ext)
    try:
        _outcome("series-bytes", lambda: read_series(p))
    finally:
        _cleanup(p)


@FUZZ
@given(
    rows=st.lists(
        st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=2, max_size=2),
        min_size=1,
        max_size=30,
    ),
    header=st.booleans(),
    csv=st.booleans(),
)
def test_series_fast_parser_gives_the_exact_parser_values(rows, header, csv):
    """numpy's parser (fast path) and the exact parser agree on every table both read."""
    import chaosynth.io.series as S

    sep = "," if csv else " "
    text = (f"a{sep}b\n" if header else "") + "\n".join(sep.join(repr(v) for v in r) for r in rows)
    p = _write(text.encode(), "t.csv" if csv else "t.txt")
    try:
        fast = S.read_series(p)
        orig = S._parse_fast
        S._parse_fast = lambda *a: None
        try:
            exact = S.read_series(p)
        finally:
            S._parse_fast = orig
        assert np.array_equal(fast.values, exact.values) and fast.names == exact.names
        OUTCOMES[("series-fast-vs-exact", "same")] += 1
    finally:
        _cleanup(p)


# --------------------------------------------------------------------------- NPY


def _npy_bytes(arr) -> bytes:
    buf = io.BytesIO()
    np.save(buf, arr, allow_pickle=True)
    return buf.getvalue()


_VALID_NPY = _npy_bytes(np.sin(np.arange(60.0) / 5).reshape(30, 2))


@FUZZ
@given(data=_mutations(_VALID_NPY))
def test_npy_mutated(data):
    from chaosynth.io.series import read_series

    p = _write(data, "m.npy")
    try:
        s = _outcome("npy-mutated", lambda: read_series(p))
        if s is not None:
            assert s.values.dtype == np.float64 and np.isfinite(s.values).all()
    finally:
        _cleanup(p)


@FUZZ
@given(
    dtype=st.sampled_from(["f8", "f4", "f2", "i8", "u1", "i2", "c16", "c8", "?", "U3", "S2", "O", "M8[s]", "m8[s]"]),
    shape=st.lists(st.integers(0, 5), min_size=0, max_size=3),
)
def test_npy_dtypes_and_shapes(dtype, shape):
    from chaosynth.io.series import read_series

    arr = np.zeros(shape, dtype=dtype) if dtype != "O" else np.array([None] * int(np.prod(shape)), dtype=object)
    p = _write(_npy_bytes(arr), "d.npy")
    try:
        s = _outcome("npy-dtype", lambda: read_series(p))
        if s is not None:
            assert dtype not in ("c16", "c8", "O", "U3", "S2"), dtype  # complex, object and text are refused
    finally:
        _cleanup(p)


# --------------------------------------------------------------------------- TOML config

_VALID_TOML = b"""[texture]
patch = 25
overlap = 10
bandwidth = 0.25
neighbours = 8
consistent = false

[series]
pull = 1.0
"""

_names = st.sampled_from(
    [
        "patch",
        "overlap",
        "bandwidth",
        "neighbours",
        "neighbors",
        "kernel",
        "jobs",
        "lag",
        "consistent",
        "local-linear",
        "pull",
        "frames",
        "fps",
        "gray",
        "crf",
        "x",
        "",
    ]
)
_values = st.one_of(
    st.integers(-(10**30), 10**30).map(str),
    st.floats(width=64).map(repr),
    st.sampled_from(
        [
            "true",
            "false",
            '"gaussian"',
            '"x"',
            "[1, 2]",
            "{a = 1}",
            "1e400",
            "nan",
            "-inf",
            "1979-05-27",
            '""',
            "[]",
            "3.7",
        ]
    ),
)
_tables = st.sampled_from(
    ["texture", "series", "mocap", "evaluate", "batch", "analyze", "textur", "render", "texture.sub", ""]
)


@FUZZ
@given(body=st.lists(st.tuples(_tables, st.lists(st.tuples(_names, _values), max_size=4)), max_size=4))
def test_config_made_up(body):
    import click

    from chaosynth.cli.config import load_config

    text = "".join(f"[{t}]\n" + "".join(f"{k} = {v}\n" for k, v in kv) for t, kv in body)
    p = _write(text.encode(), "c.toml")
    try:
        try:
            load_config(p)
            OUTCOMES[("config-made-up", "read")] += 1
        except click.UsageError as exc:
            msg = exc.format_message()
            assert msg.startswith(str(p)) and "\n" not in msg, msg
            OUTCOMES[("config-made-up", "refused")] += 1
    finally:
        _cleanup(p)


@FUZZ
@given(data=_mutations(_VALID_TOML))
def test_config_mutated(data):
    import click

    from chaosynth.cli.config import load_config

    p = _write(data, "m.toml")
    try:
        try:
            load_config(p)
            OUTCOMES[("config-mutated", "read")] += 1
        except click.UsageError as exc:
            assert "\n" not in exc.format_message()
            OUTCOMES[("config-mutated", "refused")] += 1
    finally:
        _cleanup(p)


# --------------------------------------------------------------------------- video containers


def _valid_video(ext: str) -> bytes:
    from chaosynth.io.video import write_video

    t = np.arange(6)[:, None, None, None]
    x = np.arange(8)[None, None, :, None]
    frames = (120 + 90 * np.sin(t / 2 + x / 3)).astype(np.uint8).repeat(8, axis=1).repeat(3, axis=3)
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / f"v{ext}"
        write_video(p, frames, 10)
        return p.read_bytes()


@pytest.fixture(scope="module")
def videos():
    return {ext: _valid_video(ext) for ext in (".avi", ".mkv", ".gif")}


@pytest.mark.parametrize("ext", [".avi", ".mkv", ".gif"])
def test_video_containers_mutated(videos, ext):
    from chaosynth.io.video import probe_video, read_video

    @FUZZ
    @given(data=_mutations(videos[ext]))
    def check(data):
        p = _write(data, "v" + ext)
        try:
            clip = _outcome(f"video{ext}", lambda: read_video(p))
            if clip is not None:
                assert clip.frames.dtype == np.uint8 and clip.frames.ndim == 4 and clip.n_frames >= 1
            _outcome(f"probe{ext}", lambda: probe_video(p))
        finally:
            _cleanup(p)

    check()


# --------------------------------------------------------------------------- PNG folders


def _png(arr) -> bytes:
    import imageio.v3 as iio

    return iio.imwrite("<bytes>", arr, extension=".png")


_PNGS = {
    "grey": _png(np.full((6, 5), 100, np.uint8)),
    "colour": _png(np.full((6, 5, 3), 50, np.uint8)),
    "other-size": _png(np.zeros((4, 4), np.uint8)),
    "rgba": _png(np.zeros((6, 5, 4), np.uint8)),
    "16bit": _png(np.zeros((6, 5), np.uint16)),
}


@FUZZ
@given(
    files=st.lists(
        st.tuples(
            st.sampled_from(sorted(_PNGS)), st.one_of(st.none(), st.integers(0, 60), st.binary(min_size=1, max_size=8))
        ),
        max_size=5,
    )
)
def test_png_folders(files):
    from chaosynth.io.video import read_video

    d = Path(tempfile.mkdtemp(prefix="chaosynth-fuzz-"))
    try:
        for i, (kind, damage) in enumerate(files):
            data = _PNGS[kind]
            if isinstance(damage, int):
                data = data[:damage]  # truncated
            elif isinstance(damage, bytes):
                data = data[:20] + damage + data[20 + len(damage) :]  # header bytes overwritten
            (d / f"frame_{i:03d}.png").write_bytes(data)
        clip = _outcome("png-folder", lambda: read_video(d))
        if clip is not None:
            assert clip.frames.dtype == np.uint8 and clip.n_frames == len(files)
    finally:
        import shutil

        shutil.rmtree(d, ignore_errors=True)
