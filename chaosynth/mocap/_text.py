"""Moved to :mod:`chaosynth.mocap.formats._text`; this module keeps the old imports working."""

from __future__ import annotations

from chaosynth.mocap.formats._text import (  # noqa: F401 (re-exported)
    fail,
    read_lines,
    split_lines,
    to_float,
)

__all__ = ["fail", "read_lines", "split_lines", "to_float"]
