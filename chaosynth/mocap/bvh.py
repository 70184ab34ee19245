"""Moved to :mod:`chaosynth.mocap.formats.bvh`; this module keeps the old imports working."""

from __future__ import annotations

from chaosynth.mocap.formats.bvh import (  # noqa: F401 (re-exported)
    _CHANNELS,
    BVH,
    UNITS,
    BVHText,
    NumberFormat,
    _check_order,
    _isnum,
    _scale,
    bvh_forward_kinematics,
    bvh_motion,
    number_format,
    read_bvh,
    write_bvh,
    write_bvh_like,
)

__all__ = ["BVH", "UNITS", "BVHText", "NumberFormat", "bvh_forward_kinematics", "bvh_motion", "number_format", "read_bvh", "write_bvh", "write_bvh_like"]
