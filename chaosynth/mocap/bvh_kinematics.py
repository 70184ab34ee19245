"""The maths of BVH motions: BVH channel values of an ASF pose, and the forward kinematics of a BVH.

* :func:`bvh_motion`: the MOTION block :func:`~chaosynth.mocap.formats.bvh.write_bvh`
  writes for AMC values (root position and rotation, then every bone's local
  rotation ``C · M · C⁻¹`` as Euler angles in one ``rotation_order``, each
  channel unwrapped over time).
* :func:`bvh_forward_kinematics`: joint and End Site positions of a
  :class:`~chaosynth.mocap.formats.bvh.BVH` (position channels added to the
  OFFSET, rotation channels multiplied in the order listed, first outermost).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.mocap.kinematics import local_rotations, root_transform
from chaosynth.mocap.rotations import euler_to_matrix, matrix_to_euler
from chaosynth.mocap.skeleton import Skeleton

if TYPE_CHECKING:  # pragma: no cover
    from chaosynth.mocap.formats.bvh import BVH

__all__ = ["UNITS", "bvh_motion", "bvh_forward_kinematics"]

#: Metres to the BVH length unit.
UNITS = {"m": 1.0, "cm": 100.0, "mm": 1000.0, "in": 1.0 / 0.0254}


def _check_order(rotation_order: str) -> str:
    order = str(rotation_order).upper()
    if sorted(order) != ["X", "Y", "Z"]:
        raise ParameterError(f"rotation_order: expected a permutation of XYZ, got {rotation_order!r}")
    return order


def bvh_motion(skeleton: Skeleton, values: ArrayLike, *, rotation_order: str = "ZXY", units: str = "cm") -> np.ndarray:
    """BVH channel values for AMC ``values`` (the MOTION block of :func:`~chaosynth.mocap.formats.bvh.write_bvh`).

    Parameters
    ----------
    skeleton : Skeleton
    values : np.ndarray [shape=(T, C)]
    rotation_order : str
        Euler order of every joint's rotation channels.
    units : {'m', 'cm', 'mm', 'in'}

    Returns
    -------
    np.ndarray [shape=(T, 6 + 3 B)]
        Root position and rotation, then three angles per bone in depth-first order.
    """
    order = _check_order(rotation_order)
    scale = _scale(units) * skeleton.units.metres_per_unit
    trans, root_rot = root_transform(skeleton, values)
    local = local_rotations(skeleton, values)
    cols = [trans * scale, matrix_to_euler(root_rot, order)]
    for name in skeleton.topological_order():
        cols.append(matrix_to_euler(local[name], order))
    out = np.concatenate(cols, axis=1)
    out[:, 3:] = np.unwrap(out[:, 3:], period=360.0, axis=0)
    return out


def _scale(units: str) -> float:
    if units not in UNITS:
        raise ParameterError(f"units: expected one of {sorted(UNITS)}, got {units!r}")
    return UNITS[units]


def bvh_forward_kinematics(bvh: BVH) -> tuple[np.ndarray, np.ndarray]:
    """Positions of the joints and End Sites of a BVH motion, in the file's unit.

    Position channels are added to the joint's OFFSET; rotation channels are
    multiplied in the order listed (first outermost).

    Returns
    -------
    joints : np.ndarray [shape=(T, J, 3)]
    end_sites : np.ndarray [shape=(T, E, 3)]
    """
    t = len(bvh.motion)
    gpos = np.zeros((t, len(bvh.names), 3))
    grot = np.zeros((t, len(bvh.names), 3, 3))
    for j, (chs, cols) in enumerate(zip(bvh.channels, bvh.channel_columns())):
        vals = bvh.motion[:, cols]
        offset = np.tile(bvh.offsets[j], (t, 1))
        rot_axes, rot_idx = "", []
        for k, ch in enumerate(chs):
            if ch.endswith("position"):
                offset[:, "XYZ".index(ch[0])] += vals[:, k]
            else:
                rot_axes += ch[0]
                rot_idx.append(k)
        local = euler_to_matrix(vals[:, rot_idx], rot_axes) if rot_axes else np.broadcast_to(np.eye(3), (t, 3, 3))
        p = bvh.parents[j]
        if p < 0:
            gpos[:, j], grot[:, j] = offset, local
        else:
            gpos[:, j] = gpos[:, p] + np.einsum("tij,tj->ti", grot[:, p], offset)
            grot[:, j] = grot[:, p] @ local
    ends = np.zeros((t, len(bvh.end_sites), 3))
    for e, (p, off) in enumerate(bvh.end_sites):
        ends[:, e] = gpos[:, p] + grot[:, p] @ off
    return gpos, ends
