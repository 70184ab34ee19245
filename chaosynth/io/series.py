"""Read and write multivariate time series: CSV (header optional), NPY, whitespace text."""

from __future__ import annotations

import csv
import io
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from chaosynth.errors import InputError, ParameterError
from chaosynth.io.atomic import atomic_path
from chaosynth.io.paths import input_file
from chaosynth.io.text import is_number

SERIES_SUFFIXES = (".csv", ".npy", ".txt", ".dat", ".tsv")


@dataclass(frozen=True)
class Series:
    """A table of samples.

    Attributes
    ----------
    values : np.ndarray [shape=(T, C)] float64
    names : list of str
        One per column (``x0, x1, ...`` when the file has no header).
    has_header : bool
    """

    values: np.ndarray
    names: list[str]
    has_header: bool = False


def _parse_rows(rows: list[list[str]], path: Path, first_line: int) -> Series:
    rows = [r for r in rows if any(tok.strip() for tok in r)]
    if not rows:
        raise InputError(f"{path.name}: no data rows")
    header = None
    if not all(is_number(tok) for tok in rows[0] if tok.strip()):
        header = [tok.strip() for tok in rows[0]]
        rows = rows[1:]
        first_line += 1
    if not rows:
        raise InputError(f"{path.name}: has a header but no data rows")
    width = len(rows[0])
    data = np.empty((len(rows), width))
    for i, r in enumerate(rows):
        if len(r) != width:
            raise InputError(f"{path.name} line {first_line + i}: expected {width} values, got {len(r)}")
        for j, tok in enumerate(r):
            try:
                data[i, j] = float(tok)
            except ValueError:
                col = header[j] if header and j < len(header) else f"column {j + 1}"
                raise InputError(
                    f"{path.name} line {first_line + i}: {tok.strip()!r} in {col} is not a number"
                ) from None
    names = header if header and len(header) == width else [f"x{j}" for j in range(width)]
    return Series(values=data, names=names, has_header=header is not None)


def _parse_fast(body: list[str], is_csv: bool) -> Series | None:
    """The table through numpy's C parser (10^6 rows in about a second), or None to use :func:`_parse_rows`.

    Only a well-formed table is taken here (same header rule, same width on
    every row); anything numpy refuses goes to the exact parser, which gives
    the same values (both round each number correctly) or the error with its
    line number.
    """
    lines = [ln for ln in body if ln.strip()]
    if not lines:
        return None
    split = (lambda ln: next(csv.reader([ln]))) if is_csv else (lambda ln: ln.replace(",", " ").split())
    first = split(lines[0])
    header = None
    if not all(is_number(tok) for tok in first if tok.strip()):
        header = [tok.strip() for tok in first]
        lines = lines[1:]
    if not lines:
        return None
    width = len(split(lines[0]))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # e.g. "input contained no data": leave it to the exact parser
            if is_csv:
                data = np.loadtxt(lines, delimiter=",", dtype=np.float64, ndmin=2, comments=None)
            else:
                data = np.loadtxt([ln.replace(",", " ") for ln in lines], dtype=np.float64, ndmin=2, comments=None)
    except (ValueError, TypeError, IndexError, Warning):
        return None
    if data.shape != (len(lines), width):
        return None
    names = header if header and len(header) == width else [f"x{j}" for j in range(width)]
    return Series(values=data, names=names, has_header=header is not None)


def read_series(path: str | os.PathLike[str]) -> Series:
    r"""Read a series file; the format follows the extension.

    ``.npy``: a 1-D or 2-D numeric array.  ``.csv``: comma separated, optional
    header row.  ``.txt``/``.dat``/``.tsv`` (or anything else): whitespace or tab
    separated, ``#`` comments, optional header.

    Raises
    ------
    InputError
        Missing file, unreadable content, ragged rows, non-numbers (with the line),
        NaN or infinite values.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from chaosynth.io.series import read_series
    >>> tmp = tempfile.TemporaryDirectory()
    >>> _ = (Path(tmp.name) / "xy.csv").write_text("x,y\n0,1.5\n2,-1\n")
    >>> series = read_series(Path(tmp.name) / "xy.csv")
    >>> series.names, series.values.tolist(), series.has_header
    (['x', 'y'], [[0.0, 1.5], [2.0, -1.0]], True)
    >>> tmp.cleanup()
    """
    p = input_file(path)
    if p.suffix.lower() == ".npy":
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a damaged header can make Python warn while parsing it
                arr = np.load(p, allow_pickle=False)
        except Exception as exc:  # numpy raises several types for bad files
            raise InputError(f"{p.name}: not a readable .npy array ({exc})") from None
        if arr.ndim == 1:
            arr = arr[:, None]
        if np.iscomplexobj(arr):
            raise InputError(
                f"{p.name}: complex values ({arr.dtype}); give real numbers (e.g. the real part and "
                "the imaginary part as two columns)"
            )
        if arr.ndim != 2 or not np.issubdtype(arr.dtype, np.number):
            raise InputError(f"{p.name}: expected a numeric (T,) or (T, C) array, got {arr.dtype} {arr.shape}")
        s = Series(values=arr.astype(np.float64), names=[f"x{j}" for j in range(arr.shape[1])])
    else:
        try:
            text = p.read_text(encoding="utf-8-sig")
        except (UnicodeDecodeError, OSError) as exc:
            raise InputError(f"{p.name}: cannot read as text ({exc.__class__.__name__})") from None
        lines = text.splitlines()
        start = 0
        while start < len(lines) and (not lines[start].strip() or lines[start].lstrip().startswith("#")):
            start += 1
        body = [ln for ln in lines[start:] if not ln.lstrip().startswith("#")]
        is_csv = p.suffix.lower() == ".csv"
        fast = _parse_fast(body, is_csv) if not (is_csv and '"' in text) else None
        if fast is not None:
            s = fast
        else:  # the exact parser, which also names the line of any problem
            if is_csv:
                rows = list(csv.reader(io.StringIO("\n".join(body))))
            else:
                rows = [ln.replace(",", " ").split() for ln in body]
            s = _parse_rows(rows, p, start + 1)
    bad = ~np.isfinite(s.values)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise InputError(f"{p.name}: NaN or infinite value at row {r + 1}, column {s.names[c]}")
    return s


def write_series(
    path: str | os.PathLike[str], values: np.ndarray, names: list[str] | None = None, *, header: bool = True
) -> None:
    """Write ``values [shape=(T, C)]`` as CSV or NPY (by extension), atomically.

    Examples
    --------
    CSV with a header, NPY or whitespace text, by extension:

    >>> import tempfile
    >>> import numpy as np
    >>> from chaosynth.io.series import read_series, write_series
    >>> tmp = tempfile.TemporaryDirectory()
    >>> write_series(f"{tmp.name}/xy.csv", np.array([[0.0, 1.5], [2.0, -1.0]]), ["x", "y"])
    >>> series = read_series(f"{tmp.name}/xy.csv")
    >>> series.names, series.values.tolist()
    (['x', 'y'], [[0.0, 1.5], [2.0, -1.0]])
    >>> write_series(f"{tmp.name}/xy.npy", series.values, series.names)
    >>> read_series(f"{tmp.name}/xy.npy").values.tolist()
    [[0.0, 1.5], [2.0, -1.0]]
    >>> tmp.cleanup()
    """
    p = Path(path)
    values = np.asarray(values, dtype=np.float64)
    if values.ndim != 2:
        raise ParameterError(f"values: expected shape (T, C), got {values.shape}")
    suffix = p.suffix.lower()
    if suffix not in (".csv", ".npy", ".txt"):
        raise ParameterError(f"output: unsupported extension {p.suffix!r}; use .csv, .npy or .txt")
    with atomic_path(p) as tmp:
        if suffix == ".npy":
            with open(tmp, "wb") as fh:
                np.save(fh, values)
        else:
            sep = "," if suffix == ".csv" else " "
            with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
                if header and names:
                    fh.write(sep.join(names) + "\n")
                np.savetxt(fh, values, delimiter=sep, fmt="%.10g")
