"""Rotation matrices from Euler angles and back, vectorised over leading axes.

Two conventions meet in motion capture, and both are written here in terms of
one product:

* :func:`euler_to_matrix` with ``axes="ZXY"`` returns ``Rz(a0) @ Rx(a1) @ Ry(a2)``:
  the matrix product in the written order.  This is the BVH convention (the
  first channel is the outermost rotation) and the "intrinsic" convention of
  ``scipy.spatial.transform.Rotation`` with upper-case axes.
* ASF/AMC lists rotations in the order they are *applied* to a column vector:
  ``axis 10 20 30 XYZ`` and ``dof rx ry rz`` both mean ``Rz @ Ry @ Rx`` (the
  CMU viewer and ``amc_parser`` agree).  :func:`applied_rotation` builds that.

Angles are in degrees.  Matrices act on column vectors: ``v_world = R @ v_local``.
The conversions are those of :class:`scipy.spatial.transform.Rotation`
(``from_euler`` / ``as_euler`` with upper-case, intrinsic axes).
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from chaosynth.errors import ParameterError

_AXIS_INDEX = {"X": 0, "Y": 1, "Z": 2}


def axis_rotation(axis: str, angle_deg: ArrayLike) -> np.ndarray:
    """Rotation about one coordinate axis.

    Parameters
    ----------
    axis : {'X', 'Y', 'Z'}
        Case-insensitive.
    angle_deg : array_like [shape=(...)]
        Angles in degrees.

    Returns
    -------
    np.ndarray [shape=(..., 3, 3)]
    """
    key = str(axis).upper()
    if key not in _AXIS_INDEX:
        raise ParameterError(f"axis: expected one of X, Y, Z, got {axis!r}")
    a = np.deg2rad(np.asarray(angle_deg, dtype=np.float64))
    c, s = np.cos(a), np.sin(a)
    out = np.zeros(a.shape + (3, 3))
    i = _AXIS_INDEX[key]
    j, k = (i + 1) % 3, (i + 2) % 3
    out[..., i, i] = 1.0
    out[..., j, j] = c
    out[..., k, k] = c
    out[..., j, k] = -s
    out[..., k, j] = s
    return out


def _check_axes(axes: str, n: int | None = None) -> str:
    axes = str(axes).upper()
    if not axes or any(a not in _AXIS_INDEX for a in axes):
        raise ParameterError(f"axes: expected letters from X, Y, Z, got {axes!r}")
    if n is not None and len(axes) != n:
        raise ParameterError(f"axes: expected {n} letters, got {axes!r}")
    return axes


def euler_to_matrix(angles_deg: ArrayLike, axes: str) -> np.ndarray:
    """Product of axis rotations in the written order (BVH / intrinsic).

    Parameters
    ----------
    angles_deg : array_like [shape=(..., len(axes))]
        ``angles_deg[..., k]`` is the angle about ``axes[k]``.
    axes : str
        One to three letters, e.g. ``'ZXY'``.

    Returns
    -------
    np.ndarray [shape=(..., 3, 3)]
        ``R_{axes[0]} @ R_{axes[1]} @ ...``.
    """
    axes = _check_axes(axes)
    ang = np.asarray(angles_deg, dtype=np.float64)
    if ang.shape[-1:] != (len(axes),):
        raise ParameterError(f"angles_deg: last dimension must be {len(axes)} for axes {axes!r}, got shape {ang.shape}")
    if all(a != b for a, b in zip(axes, axes[1:])):
        flat = ang.reshape(-1, len(axes))
        mats = Rotation.from_euler(axes, flat, degrees=True).as_matrix()  # upper case: intrinsic, first outermost
        return mats.reshape(ang.shape[:-1] + (3, 3))
    out = axis_rotation(axes[0], ang[..., 0])
    for k in range(1, len(axes)):
        out = out @ axis_rotation(axes[k], ang[..., k])
    return out


def applied_rotation(angles_deg: ArrayLike, axes: str) -> np.ndarray:
    """Rotations applied in the listed order (ASF ``axis`` and ``dof``).

    ``applied_rotation([a, b, c], 'XYZ') == Rz(c) @ Ry(b) @ Rx(a)``.

    Parameters
    ----------
    angles_deg : array_like [shape=(..., len(axes))]
    axes : str

    Returns
    -------
    np.ndarray [shape=(..., 3, 3)]
    """
    axes = _check_axes(axes)
    ang = np.asarray(angles_deg, dtype=np.float64)
    return euler_to_matrix(ang[..., ::-1], axes[::-1])


def matrix_to_euler(matrix: ArrayLike, axes: str) -> np.ndarray:
    """Inverse of :func:`euler_to_matrix` for three distinct axes.

    The middle angle is in [-90, 90], the others in (-180, 180].  At gimbal
    lock (middle angle ±90) the last angle is set to 0.

    Parameters
    ----------
    matrix : array_like [shape=(..., 3, 3)]
        Rotation matrices.
    axes : str
        Three distinct letters, e.g. ``'ZXY'``.

    Returns
    -------
    np.ndarray [shape=(..., 3)]
        Degrees, ``euler_to_matrix(result, axes)`` reproduces ``matrix``.
    """
    axes = _check_axes(axes, 3)
    if len(set(axes)) != 3:
        raise ParameterError(f"axes: expected three distinct axes, got {axes!r}")
    r = np.asarray(matrix, dtype=np.float64)
    if r.shape[-2:] != (3, 3):
        raise ParameterError(f"matrix: expected shape (..., 3, 3), got {r.shape}")
    flat = r.reshape(-1, 3, 3)
    if len(flat) == 0:
        return np.zeros(r.shape[:-2] + (3,))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy's "Gimbal lock detected": last angle set to 0
        out = Rotation.from_matrix(flat).as_euler(axes, degrees=True)
    return wrap_degrees(out.reshape(r.shape[:-2] + (3,)))


def wrap_degrees(angles: ArrayLike, centre: ArrayLike = 0.0) -> np.ndarray:
    """Wrap angles into ``(centre - 180, centre + 180]``.

    Parameters
    ----------
    angles : array_like [shape=(...)]
    centre : float or array_like broadcastable to ``angles``

    Returns
    -------
    np.ndarray [shape=(...)]
    """
    x = np.asarray(angles, dtype=np.float64) - centre
    w = x - 360.0 * np.ceil((x - 180.0) / 360.0)
    return w + centre
