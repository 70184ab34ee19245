"""Moved: this module keeps the old imports working.

The skeleton data model is :mod:`chaosynth.mocap.skeleton`, the ASF reader
:mod:`chaosynth.mocap.formats.asf`.
"""

from __future__ import annotations

from chaosynth.mocap.formats.asf import (  # noqa: F401 (re-exported)
    _PAIR,
    _check_reachable,
    _parse,
    _Parser,
    parse_asf,
    read_asf,
)
from chaosynth.mocap.skeleton import (  # noqa: F401 (re-exported)
    BONE_DOFS,
    CMU_AMC_ORDER,
    INCH,
    ROOT,
    ROOT_CHANNELS,
    ROTATION_DOFS,
    Bone,
    Skeleton,
    Units,
    _frozen,
)

__all__ = [
    "parse_asf",
    "read_asf",
    "BONE_DOFS",
    "CMU_AMC_ORDER",
    "INCH",
    "ROOT",
    "ROOT_CHANNELS",
    "ROTATION_DOFS",
    "Bone",
    "Skeleton",
    "Units",
]
