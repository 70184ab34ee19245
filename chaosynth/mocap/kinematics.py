"""Forward kinematics of ASF skeletons driven by AMC channel values.

Conventions (CMU amc viewer, ``amc_parser``):

* a bone's local frame ``C`` comes from its ``axis`` angles applied in
  ``axis_order`` (``XYZ``: ``C = Rz @ Ry @ Rx``);
* its motion rotation ``M`` comes from the dof angles applied in the order of
  ``dof`` (``rx ry rz``: ``M = Rz @ Ry @ Rx``);
* global rotation ``L = L_parent @ C @ M @ C⁻¹``; bone end = parent end +
  length · ``L @ direction``;
* translation dofs ``tx ty tz`` of a bone (not in CMU files; they carry the
  position channels of BVH joints) move its end by ``L @ (tx, ty, tz)``:
  end = parent end + ``L @ (length · direction + t)``;
* root: translation ``root position + (TX, TY, TZ)``, rotation
  ``L_root = C_root @ R @ C_root⁻¹`` with ``R`` from ``RX RY RZ`` applied in
  the root ``axis`` order and ``C_root`` from the root ``orientation``.

Lengths and root translations are converted to metres: value / units.length × 0.0254.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.mocap.rotations import applied_rotation
from chaosynth.mocap.skeleton import ROOT, ROTATION_DOFS, Skeleton


def joint_names(skeleton: Skeleton) -> list[str]:
    """Names of the joints returned by :func:`forward_kinematics`.

    Returns
    -------
    list of str [length J]
        ``'root'`` then every bone (its end point) in file order.
    """
    return [ROOT, *skeleton.bone_names]


def parent_indices(skeleton: Skeleton) -> np.ndarray:
    """Index in :func:`joint_names` of each joint's parent (-1 for the root).

    Returns
    -------
    np.ndarray [shape=(J,), dtype=int]
    """
    idx = {n: i for i, n in enumerate(joint_names(skeleton))}
    return np.array([-1] + [idx[skeleton.hierarchy[b]] for b in skeleton.bone_names])


def _as_values(skeleton: Skeleton, values) -> tuple[np.ndarray, bool]:
    v = np.asarray(values, dtype=np.float64)
    single = v.ndim == 1
    if single:
        v = v[None, :]
    c = skeleton.n_channels
    if v.ndim != 2 or v.shape[1] != c:
        raise ParameterError(f"values: expected shape (T, {c}) for skeleton {skeleton.source}, got {np.shape(values)}")
    if not np.all(np.isfinite(v)):
        raise ParameterError("values: contains NaN or infinite values")
    return v, single


def root_transform(skeleton: Skeleton, values: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Root translation (file units) and rotation per frame.

    Parameters
    ----------
    skeleton : Skeleton
    values : np.ndarray [shape=(T, C)]

    Returns
    -------
    translation : np.ndarray [shape=(T, 3)]
    rotation : np.ndarray [shape=(T, 3, 3)]
    """
    v, _ = _as_values(skeleton, values)
    order = skeleton.root_order
    t = np.tile(np.asarray(skeleton.root_position, dtype=np.float64), (len(v), 1))
    ang = np.zeros((len(v), 3))
    for k, ch in enumerate(order):
        axis = "XYZ".index(ch[1])
        if ch[0] == "T":
            t[:, axis] += v[:, k]
        else:
            ang[:, axis] = v[:, k]
    ax = skeleton.root_axis
    rot = applied_rotation(ang[:, ["XYZ".index(a) for a in ax]], ax)
    c = applied_rotation(np.asarray(skeleton.root_orientation), ax)
    return t, c @ rot @ c.T


def local_rotations(skeleton: Skeleton, values: ArrayLike) -> dict[str, np.ndarray]:
    """Each bone's rotation relative to its parent, ``C @ M @ C⁻¹``.

    Parameters
    ----------
    skeleton : Skeleton
    values : np.ndarray [shape=(T, C)]

    Returns
    -------
    dict of str to np.ndarray [shape=(T, 3, 3)]
        Keyed by bone name; bones without rotation dofs map to identity.

    Raises
    ------
    ParameterError
        A bone has a length dof (``l``).
    """
    v, _ = _as_values(skeleton, values)
    slices = skeleton.channel_slices()
    out = {}
    eye = np.broadcast_to(np.eye(3), (len(v), 3, 3))
    for bone in skeleton.bones:
        if "l" in bone.dof:
            raise ParameterError(f"bone {bone.name!r}: dof 'l' not supported by forward kinematics")
        rot = [k for k, d in enumerate(bone.dof) if d in ROTATION_DOFS]
        if not rot:
            out[bone.name] = eye
            continue
        cols = v[:, slices[bone.name]][:, rot]
        m = applied_rotation(cols, "".join(bone.dof[k][1] for k in rot))
        c = applied_rotation(bone.axis, bone.axis_order)
        out[bone.name] = c @ m @ c.T
    return out


def forward_kinematics(skeleton: Skeleton, values: ArrayLike, *, metres: bool = True) -> np.ndarray:
    """Joint positions of every frame, vectorised over frames.

    Parameters
    ----------
    skeleton : Skeleton
    values : np.ndarray [shape=(T, C)] or [shape=(C,)]
        AMC channels in ``skeleton.channel_names()`` order.
    metres : bool
        Convert to metres (default) or keep file units.

    Returns
    -------
    positions : np.ndarray [shape=(T, J, 3)] or [shape=(J, 3)]
        Joints in :func:`joint_names` order (root, then each bone's end).
    """
    v, single = _as_values(skeleton, values)
    pos, rot = _global(skeleton, v)
    names = joint_names(skeleton)
    out = np.stack([pos[n] for n in names], axis=1)
    if metres:
        out = out * skeleton.units.metres_per_unit
    return out[0] if single else out


def global_rotations(skeleton: Skeleton, values: ArrayLike) -> np.ndarray:
    """Global rotation ``L`` of the root and of every bone.

    Returns
    -------
    np.ndarray [shape=(T, J, 3, 3)]
        In :func:`joint_names` order.
    """
    v, _ = _as_values(skeleton, values)
    _, rot = _global(skeleton, v)
    return np.stack([rot[n] for n in joint_names(skeleton)], axis=1)


def _global(skeleton: Skeleton, v: np.ndarray):
    trans, root_rot = root_transform(skeleton, v)
    local = local_rotations(skeleton, v)
    slices = skeleton.channel_slices()
    pos = {ROOT: trans}
    rot = {ROOT: root_rot}
    for name in skeleton.topological_order():
        bone = skeleton.bone(name)
        parent = skeleton.hierarchy[name]
        g = rot[parent] @ local[name]
        rot[name] = g
        seg = bone.length * np.asarray(bone.direction)
        moves = [k for k, d in enumerate(bone.dof) if d in ("tx", "ty", "tz")]
        if moves:
            t = np.zeros((len(v), 3))
            cols = v[:, slices[name]]
            for k in moves:
                t[:, "xyz".index(bone.dof[k][1])] = cols[:, k]
            pos[name] = pos[parent] + np.einsum("tij,tj->ti", g, seg[None, :] + t)
        else:
            pos[name] = pos[parent] + g @ seg
    return pos, rot


def bone_lengths(skeleton: Skeleton, positions: ArrayLike | None = None) -> np.ndarray:
    """Bone lengths in metres: from the ASF, or measured on FK positions.

    Parameters
    ----------
    skeleton : Skeleton
    positions : np.ndarray [shape=(T, J, 3)], optional
        Output of :func:`forward_kinematics` (metres).

    Returns
    -------
    np.ndarray [shape=(B,)] when ``positions`` is None, else [shape=(T, B)]
        One per bone in file order.
    """
    if positions is None:
        return np.array([b.length for b in skeleton.bones]) * skeleton.units.metres_per_unit
    p = np.asarray(positions, dtype=np.float64)
    j = len(skeleton.bones) + 1
    if p.ndim != 3 or p.shape[1:] != (j, 3):
        raise ParameterError(f"positions: expected shape (T, {j}, 3), got {p.shape}")
    par = parent_indices(skeleton)[1:]
    return np.linalg.norm(p[:, 1:] - p[:, par], axis=-1)
