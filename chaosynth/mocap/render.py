"""Stick-figure frames of a motion (the look of the paper's Fig. 8), drawn with OpenCV.

A camera at a fixed direction follows the root horizontally (smoothed over
``follow`` frames so the hip sway does not shake the picture) and looks at the
figure's mid height.  A grid on the ground (X–Z plane, at the lowest joint
height of the clip) shows the walker's progress; hands and feet leave
coloured trails (right red, left blue, head green).  Frames are RGB.
"""

from __future__ import annotations

from typing import Iterator

import cv2
import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.mocap.kinematics import forward_kinematics, joint_names, parent_indices
from chaosynth.mocap.skeleton import Skeleton
from chaosynth.validation import positive_float, positive_int

RED, BLUE, GREEN = (220, 30, 30), (30, 60, 220), (20, 160, 40)
#: Joint whose trail is drawn, and its colour (RGB).
TRAILS = (("rhand", RED), ("rfoot", RED), ("lhand", BLUE), ("lfoot", BLUE), ("head", GREEN))
BACKGROUND, GRID, BONE = (250, 250, 250), (200, 200, 205), (40, 40, 40)
_SHIFT = 4  # sub-pixel bits for cv2 drawing
_NEAR = 0.05  # metres


class _Camera:
    def __init__(self, positions, size, *, azimuth, elevation, distance, fov, projection, follow):
        root = positions[:, 0]
        k = min(follow, len(root)) | 1
        pad = np.pad(root[:, [0, 2]], ((k // 2, k // 2), (0, 0)), mode="edge")
        kernel = np.ones(k) / k
        smooth = np.column_stack([np.convolve(pad[:, i], kernel, mode="valid") for i in range(2)])
        self.ground = float(positions[..., 1].min())
        mid = self.ground + 0.5 * (float(positions[..., 1].max()) - self.ground)
        self.targets = np.column_stack([smooth[:, 0], np.full(len(root), mid), smooth[:, 1]])
        if azimuth is None:
            d = root[-1, [0, 2]] - root[0, [0, 2]]
            travel = np.degrees(np.arctan2(d[0], d[1])) if np.hypot(*d) > 0.2 else 0.0
            azimuth = travel - 60.0  # from the walker's right, a little in front
        az, el = np.radians(azimuth), np.radians(elevation)
        offset = np.array([np.cos(el) * np.sin(az), np.sin(el), np.cos(el) * np.cos(az)])
        self.offset = distance * offset
        fwd = -offset
        right = np.cross(fwd, [0.0, 1.0, 0.0])
        right /= np.linalg.norm(right)
        self.basis = np.stack([right, np.cross(right, fwd), fwd])  # rows: x, y, z of the camera
        w, h = size
        self.centre = np.array([w / 2.0, h / 2.0])
        self.focal = (h / 2.0) / np.tan(np.radians(fov) / 2.0)
        self.ortho = projection == "orthographic"
        self.ortho_scale = self.focal / distance

    def to_camera(self, t, points):
        return (points - (self.targets[t] + self.offset)) @ self.basis.T

    def project(self, cam):
        """Pixels (fixed point, ``_SHIFT`` bits) of camera-space points in front of the camera."""
        if self.ortho:
            uv = cam[..., :2] * self.ortho_scale
        else:
            uv = cam[..., :2] * (self.focal / np.maximum(cam[..., 2:3], _NEAR))
        px = self.centre + uv * np.array([1.0, -1.0])
        return np.round(np.clip(px, -1e5, 1e5) * (1 << _SHIFT)).astype(np.int64)

    def segments(self, t, a, b):
        """Clip world segments ``a[i]``-``b[i]`` (shape (N, 3)) to the near plane.

        Returns pixel endpoints as lists of int pairs, for the segments kept.
        """
        ca, cb = self.to_camera(t, np.asarray(a, float)), self.to_camera(t, np.asarray(b, float))
        keep = np.ones(len(ca), bool)
        if not self.ortho:
            za, zb = ca[:, 2:3], cb[:, 2:3]
            keep = ((za >= _NEAR) | (zb >= _NEAR))[:, 0]
            dz = np.where(np.abs(zb - za) < 1e-12, 1e-12, zb - za)
            ca = np.where(za < _NEAR, ca + (cb - ca) * (_NEAR - za) / dz, ca)
            cb = np.where(zb < _NEAR, cb + (ca - cb) * (_NEAR - zb) / -dz, cb)
        pa, pb = self.project(ca[keep]), self.project(cb[keep])
        return pa.tolist(), pb.tolist(), keep


def _draw_grid(img, cam, t, spacing, extent):
    cx, _, cz = cam.targets[t]
    y = cam.ground
    lo_x, lo_z = np.floor((cx - extent) / spacing) * spacing, np.floor((cz - extent) / spacing) * spacing
    n = int(round(2 * extent / spacing)) + 2
    k = np.arange(n) * spacing
    hi_x, hi_z = lo_x + k[-1], lo_z + k[-1]
    ones = np.ones(n)
    a = np.concatenate([np.column_stack([lo_x + k, y * ones, lo_z * ones]),
                        np.column_stack([lo_x * ones, y * ones, lo_z + k])])  # fmt: skip
    b = np.concatenate([np.column_stack([lo_x + k, y * ones, hi_z * ones]),
                        np.column_stack([hi_x * ones, y * ones, lo_z + k])])  # fmt: skip
    pa, pb, _ = cam.segments(t, a, b)
    for p, q in zip(pa, pb):
        cv2.line(img, p, q, GRID, 1, cv2.LINE_AA, _SHIFT)


def _fade(colours, ages) -> list:
    """Blend trail colours [N, 3] towards the background by ``ages`` [N, 1] in [0, 1)."""
    bg = np.array(BACKGROUND, float)
    return np.round(colours + (bg - colours) * ages * 0.8).astype(int).tolist()


def iter_stick_figure(
    skeleton: Skeleton,
    values: ArrayLike,
    *,
    size: tuple[int, int] = (480, 360),
    trail: int = 30,
    projection: str = "perspective",
    azimuth: float | None = None,
    elevation: float = 12.0,
    distance: float = 4.5,
    fov: float = 40.0,
    follow: int = 61,
    grid: float = 0.5,
) -> Iterator[np.ndarray]:
    """The frames of :func:`render_stick_figure` one at a time (same arguments).

    Arguments are checked and forward kinematics is run before this returns;
    each frame is drawn when it is asked for.
    """
    try:
        w, h = (positive_int(v, "size") for v in size)
    except (TypeError, ValueError):
        raise ParameterError(f"size: expected (width, height), got {size!r}") from None
    trail = positive_int(trail, "trail", minimum=0)
    follow = positive_int(follow, "follow")
    if projection not in ("perspective", "orthographic"):
        raise ParameterError(f"projection: expected 'perspective' or 'orthographic', got {projection!r}")
    distance, grid = positive_float(distance, "distance"), positive_float(grid, "grid")
    if not 1.0 <= float(fov) < 170.0:
        raise ParameterError(f"fov: expected degrees in [1, 170), got {fov!r}")
    pos = forward_kinematics(skeleton, values)
    if pos.ndim == 2:
        pos = pos[None]
    cam = _Camera(pos, (w, h), azimuth=azimuth, elevation=elevation, distance=distance, fov=fov,
                  projection=projection, follow=follow)  # fmt: skip
    return _frames(skeleton, pos, cam, (w, h), trail, grid, distance * 2.0)


def _frames(skeleton, pos, cam, size, trail, grid, extent) -> Iterator[np.ndarray]:
    w, h = size
    names = joint_names(skeleton)
    parents = parent_indices(skeleton)
    trails = [(names.index(n), c) for n, c in TRAILS if n in names]
    for t in range(len(pos)):
        img = np.empty((h, w, 3), np.uint8)
        img[:] = BACKGROUND
        _draw_grid(img, cam, t, grid, extent)
        start = max(0, t - trail)
        if trails and t > start:
            idx = [j for j, _ in trails]
            a = pos[start:t, idx].reshape(-1, 3)
            b = pos[start + 1 : t + 1, idx].reshape(-1, 3)
            pa, pb, keep = cam.segments(t, a, b)
            ages = np.repeat((t - 1 - np.arange(start, t)) / max(trail, 1), len(idx))[keep]
            colours = _fade(np.tile([c for _, c in trails], (t - start, 1))[keep], ages[:, None])
            for p, q, col in zip(pa, pb, colours):
                cv2.line(img, p, q, col, 2, cv2.LINE_AA, _SHIFT)
        cam_pts = cam.to_camera(t, pos[t])
        px = cam.project(cam_pts)
        visible = cam.ortho | (cam_pts[:, 2] > _NEAR)
        for j in range(1, len(names)):
            p = parents[j]
            if visible[j] and visible[p]:
                cv2.line(img, tuple(px[p]), tuple(px[j]), BONE, 3, cv2.LINE_AA, _SHIFT)
        radius = max(2, int(round(h / 120))) << _SHIFT
        for j in range(len(names)):
            if visible[j]:
                cv2.circle(img, tuple(px[j]), radius, BONE, -1, cv2.LINE_AA, _SHIFT)
        yield img


def render_stick_figure(
    skeleton: Skeleton,
    values: ArrayLike,
    *,
    size: tuple[int, int] = (480, 360),
    trail: int = 30,
    projection: str = "perspective",
    azimuth: float | None = None,
    elevation: float = 12.0,
    distance: float = 4.5,
    fov: float = 40.0,
    follow: int = 61,
    grid: float = 0.5,
) -> np.ndarray:
    """Draw a stick figure for every frame.

    Parameters
    ----------
    skeleton : Skeleton
    values : np.ndarray [shape=(T, C)]
        AMC channels in ``skeleton.channel_names()`` order.
    size : (int, int)
        Width and height in pixels.
    trail : int
        Frames of hand, foot and head trails (0: none).
    projection : {'perspective', 'orthographic'}
    azimuth : float, optional
        Degrees about Y of the camera seen from the target (0: camera on +Z).
        Default: from the walker's right and a little in front, by the net
        direction of travel.
    elevation : float
        Degrees above the horizon.
    distance : float
        Metres from the followed point.
    fov : float
        Vertical field of view, degrees (orthographic: the same framing at ``distance``).
    follow : int
        Frames of the moving average of the root that the camera follows.
    grid : float
        Ground grid spacing, metres.

    Returns
    -------
    frames : np.ndarray [shape=(T, H, W, 3), dtype=uint8]
        RGB.  For long motions use :func:`iter_stick_figure`.
    """
    gen = iter_stick_figure(skeleton, values, size=size, trail=trail, projection=projection, azimuth=azimuth,
                            elevation=elevation, distance=distance, fov=fov, follow=follow, grid=grid)  # fmt: skip
    first = next(gen)
    t = 1 if np.ndim(values) == 1 else np.shape(values)[0]
    out = np.empty((t,) + first.shape, np.uint8)
    out[0] = first
    for i, img in enumerate(gen, 1):
        out[i] = img
    return out
