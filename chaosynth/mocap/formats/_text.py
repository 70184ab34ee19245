"""Reading text files for the mocap parsers: any line ending, errors with file and line."""

from __future__ import annotations

import os
from pathlib import Path

from chaosynth.errors import InputError


def read_lines(path: str | os.PathLike) -> tuple[str, list[str]]:
    """Return ``(display name, lines)`` of a text file; LF, CRLF and CR all accepted.

    Raises
    ------
    InputError
        The file is missing, unreadable or not text.
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InputError(f"{p}: cannot read ({exc.strerror or exc})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    if "\x00" in text:
        raise InputError(f"{p.name}: is a binary file, not text")
    return p.name, split_lines(text)


def split_lines(text: str) -> list[str]:
    """Split on LF, CRLF or CR only (not on the other characters ``str.splitlines`` uses)."""
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def fail(name: str, lineno: int, message: str) -> InputError:
    """An :class:`InputError` reading ``'<name> line <lineno>: <message>'``."""
    return InputError(f"{name} line {lineno}: {message}")


def to_float(token: str, name: str, lineno: int, what: str = "value", *, allow_inf: bool = False) -> float:
    """``float(token)`` or an :class:`InputError` naming the file and line.

    NaN is always refused, infinities unless ``allow_inf`` (ASF limits may be ``inf``).
    """
    try:
        x = float(token)
    except ValueError:
        raise fail(name, lineno, f"{what} {token!r} is not a number") from None
    if x != x or (not allow_inf and x in (float("inf"), float("-inf"))):
        raise fail(name, lineno, f"{what} {token!r} is not a finite number")
    return x
