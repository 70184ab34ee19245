"""Moved to :mod:`chaosynth.mocap.formats.bvh` (the maths to :mod:`chaosynth.mocap.bvh_kinematics`); this module keeps the old imports working."""

from __future__ import annotations

from chaosynth.mocap.bvh_kinematics import (  # noqa: F401 (re-exported)
    UNITS,
    _check_order,
    _scale,
    bvh_forward_kinematics,
    bvh_motion,
)
from chaosynth.mocap.formats.bvh import (  # noqa: F401 (re-exported)
    _CHANNELS,
    BVH,
    BVHText,
    NumberFormat,
    _isnum,
    number_format,
    read_bvh,
    write_bvh,
    write_bvh_like,
)

__all__ = [
    "BVH",
    "UNITS",
    "BVHText",
    "NumberFormat",
    "bvh_forward_kinematics",
    "bvh_motion",
    "number_format",
    "read_bvh",
    "write_bvh",
    "write_bvh_like",
]
