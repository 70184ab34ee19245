"""Moved to :mod:`chaosynth.mocap.formats.amc`; this module keeps the old imports working."""

from __future__ import annotations

from chaosynth.mocap.formats.amc import (  # noqa: F401 (re-exported)
    DEFAULT_HEADER,
    Motion,
    _check_frame_number,
    _is_float,
    _parse,
    _radians,
    format_number,
    parse_amc,
    read_amc,
    write_amc,
)

__all__ = ["DEFAULT_HEADER", "Motion", "format_number", "parse_amc", "read_amc", "write_amc"]
