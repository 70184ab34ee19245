"""From AMC channels to the series that is embedded, and back.

:class:`MotionEncoding` turns ``values [shape=(T, C)]`` into a stationary
``series [shape=(T, K)]``:

* **Heading.**  The root rotation ``R`` (from ``RX RY RZ`` applied in the
  root ``axis`` order, see :mod:`chaosynth.mocap.skeleton`; for CMU's
  ``axis XYZ``: ``R = Rz(RZ) @ Ry(RY) @ Rx(RX)``) is split as
  ``R = Ry(yaw) @ Rx(pitch) @ Rz(roll)`` (Y up).  ``yaw = atan2(f_x, f_z)``
  where ``f = R @ (0, 0, 1)`` is the body's forward axis (CMU skeletons face
  +Z at rest): the heading of the forward vector projected on the ground,
  which does not depend on the root's Euler order and stays defined when
  ``RX`` or ``RZ`` are large (a forward vector pointing straight up or down
  falls back to the body's left axis ``R @ (1, 0, 0)``).  ``pitch`` and ``roll`` are kept as values.
* **Yaw rate.**  Row ``t`` holds ``yaw[t] - yaw[t-1]`` (wrapped to
  (-180, 180]); decoding integrates it from the yaw of the initial frame.
* **Ground-plane velocity.**  ``(TX, TZ)[t] - (TX, TZ)[t-1]`` rotated into the
  heading frame of frame ``t-1`` (``Ry(-yaw[t-1])``), columns ``root.vx``
  (to the body's left, +X at rest) and ``root.vz`` (forward); decoding
  rotates back and integrates from the initial frame, so a walker keeps
  walking the way it faces.  Row 0, which has no predecessor, repeats row 1.
* ``TY`` and every bone channel are kept as values; angles are unwrapped
  (period 360) along time.
* Columns whose standard deviation is below ``constant_tol`` (fingers,
  clavicles and so on in CMU) are *carried*: left out of the series and
  restored at their mean on decoding.

``decode(encode(x), x[0])`` reproduces ``x`` (angles modulo 360, carried
columns to within their tiny spread).  To decode a continuation ``future``
of ``encode(x)``, decode ``np.vstack([encode(x)[-1:], future])`` with
``x[-1]`` as the initial frame and drop the first row.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.mocap.gait import foot_heights, foot_skating, forward_speed, gait_period  # noqa: F401
from chaosynth.mocap.kinematics import root_transform
from chaosynth.mocap.rotations import axis_rotation, euler_to_matrix, matrix_to_euler, wrap_degrees
from chaosynth.mocap.skeleton import ROOT_CHANNELS, Skeleton

__all__ = ["MotionEncoding", "clamp_to_limits", "heading", "foot_heights", "gait_period",
           "forward_speed", "foot_skating"]  # fmt: skip

ROOT_FEATURES = ("root.vx", "root.vz", "root.TY", "root.yaw_rate", "root.pitch", "root.roll")


def _values(skeleton: Skeleton, values: ArrayLike, name: str = "values", min_length: int = 1) -> np.ndarray:
    v = np.asarray(values, dtype=np.float64)
    c = skeleton.n_channels
    if v.ndim != 2 or v.shape[1] != c or len(v) < min_length:
        raise ParameterError(f"{name}: expected shape (T, {c}) with T >= {min_length}, got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ParameterError(f"{name}: contains NaN or infinite values")
    return v


def heading(rotation: ArrayLike) -> np.ndarray:
    """Yaw, pitch and roll of root rotations: ``R = Ry(yaw) @ Rx(pitch) @ Rz(roll)``.

    Parameters
    ----------
    rotation : np.ndarray [shape=(..., 3, 3)]

    Returns
    -------
    np.ndarray [shape=(..., 3)]
        Degrees; yaw = atan2(f_x, f_z) of the forward axis ``f = R[:, 2]``.
    """
    return matrix_to_euler(rotation, "YXZ")


def _root_euler(skeleton: Skeleton, rot: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Root ``RX RY RZ`` (indexed X, Y, Z) of rotations ``rot [T, 3, 3]``, continuous from ``reference``."""
    ax = skeleton.root_axis
    c = euler_to_matrix(np.asarray(skeleton.root_orientation)[::-1], ax[::-1])
    r = np.swapaxes(c, -1, -2) @ rot @ c  # remove the root's local frame
    rev = matrix_to_euler(r, ax[::-1])  # angles of ax reversed
    alt = rev + np.array([180.0, 0.0, 180.0])
    alt[:, 1] = 180.0 - rev[:, 1]
    cands = np.stack([rev[:, ::-1], alt[:, ::-1]], axis=1)  # (T, 2, 3) in ax order
    choice = np.zeros(len(r), dtype=int)
    ref = np.asarray(reference, dtype=np.float64)
    for t in range(len(r)):
        d = np.abs(wrap_degrees(cands[t] - ref)).sum(axis=1)
        choice[t] = int(d[1] < d[0] - 1e-9)
        ref = cands[t, choice[t]]
    chosen = cands[np.arange(len(r)), choice]
    out = np.zeros((len(r), 3))
    out[:, ["XYZ".index(a) for a in ax]] = chosen
    return out


@dataclass(frozen=True, eq=False)
class MotionEncoding:
    """Fitted map between AMC values ``[T, C]`` and the embedded series ``[T, K]``.

    Build with :meth:`fit`.  See the module docstring for the definitions.

    Attributes
    ----------
    skeleton : Skeleton
    feature_names : tuple of str [length F]
        ``ROOT_FEATURES`` then every non-root channel.
    carried : np.ndarray [shape=(F,), dtype=bool]
        Columns left out of the series.
    carried_values : np.ndarray [shape=(F,)]
        Their fitted means (0 elsewhere).
    constant_tol : float
    """

    skeleton: Skeleton
    feature_names: tuple
    carried: np.ndarray
    carried_values: np.ndarray
    constant_tol: float

    @classmethod
    def fit(cls, skeleton: Skeleton, values: ArrayLike, *, constant_tol: float = 1e-6) -> MotionEncoding:
        """Decide which columns are carried, from a motion's values.

        Parameters
        ----------
        skeleton : Skeleton
            Its root order must contain all of TX TY TZ RX RY RZ.
        values : np.ndarray [shape=(T, C)]
        constant_tol : float
            Standard deviation (degrees or file units, after unwrapping) under
            which a column is carried.
        """
        if sorted(skeleton.root_order) != sorted(ROOT_CHANNELS):
            raise ParameterError(f"skeleton: root order {skeleton.root_order} lacks some of {ROOT_CHANNELS}")
        if not (np.isfinite(constant_tol) and constant_tol >= 0):
            raise ParameterError(f"constant_tol: must be a finite number >= 0, got {constant_tol!r}")
        names = ROOT_FEATURES + tuple(skeleton.channel_names()[len(skeleton.root_order) :])
        base = cls(skeleton, names, np.zeros(len(names), bool), np.zeros(len(names)), float(constant_tol))
        feats = base.features(values)
        carried = feats.std(axis=0) < constant_tol if len(feats) > 1 else np.zeros(len(names), bool)
        carried_values = np.where(carried, feats.mean(axis=0), 0.0)
        carried.flags.writeable = False
        carried_values.flags.writeable = False
        return cls(skeleton, names, carried, carried_values, float(constant_tol))

    # -- layout ------------------------------------------------------------------
    @property
    def series_names(self) -> list[str]:
        """Names of the K series columns."""
        return [n for n, c in zip(self.feature_names, self.carried) if not c]

    @property
    def carried_names(self) -> list[str]:
        """Names of the features carried as constants (not modelled)."""
        return [n for n, c in zip(self.feature_names, self.carried) if c]

    @property
    def n_series(self) -> int:
        """Number of features modelled as series (those not carried)."""
        return int((~self.carried).sum())

    def _bone_angle_mask(self) -> np.ndarray:
        return self.skeleton.angle_channels()[len(self.skeleton.root_order) :]

    def _root_columns(self) -> dict[str, int]:
        return {ch: i for i, ch in enumerate(self.skeleton.root_order)}

    # -- encode ------------------------------------------------------------------
    def features(self, values: ArrayLike) -> np.ndarray:
        """All F columns (carried ones included).

        Parameters
        ----------
        values : np.ndarray [shape=(T, C)]

        Returns
        -------
        np.ndarray [shape=(T, F)]
        """
        skel = self.skeleton
        v = _values(skel, values)
        n_root = len(skel.root_order)
        col = self._root_columns()
        _, rot = root_transform(skel, v)
        ypr = np.unwrap(heading(rot), period=360.0, axis=0)
        yaw = ypr[:, 0]
        rate = np.zeros(len(v))
        vel = np.zeros((len(v), 2))
        if len(v) > 1:
            rate[1:] = wrap_degrees(np.diff(yaw))
            d = np.diff(v[:, [col["TX"], col["TZ"]]], axis=0)
            a = np.deg2rad(yaw[:-1])
            c, s = np.cos(a), np.sin(a)
            vel[1:, 0] = c * d[:, 0] - s * d[:, 1]
            vel[1:, 1] = s * d[:, 0] + c * d[:, 1]
            rate[0], vel[0] = rate[1], vel[1]
        bones = v[:, n_root:].copy()
        ang = self._bone_angle_mask()
        bones[:, ang] = np.unwrap(bones[:, ang], period=360.0, axis=0)
        root = np.column_stack([vel, v[:, col["TY"]], rate, ypr[:, 1], ypr[:, 2]])
        return np.concatenate([root, bones], axis=1)

    def encode(self, values: ArrayLike) -> np.ndarray:
        """The series to embed.

        Parameters
        ----------
        values : np.ndarray [shape=(T, C)]

        Returns
        -------
        series : np.ndarray [shape=(T, K)]
            Columns named by :attr:`series_names`.
        """
        return self.features(values)[:, ~self.carried]

    # -- decode ------------------------------------------------------------------
    def decode(self, series: ArrayLike, initial_frame_values: ArrayLike, *, wrap: str = "pm180") -> np.ndarray:
        """AMC values from a series.

        Parameters
        ----------
        series : np.ndarray [shape=(T, K)]
        initial_frame_values : np.ndarray [shape=(C,)]
            AMC values of the first decoded frame; only its TX, TZ, yaw (and,
            to choose between equivalent Euler triples, its RX RY RZ) are used.
        wrap : {'pm180', 'limits'}
            Angles go to (-180, 180], or to within 180° of the middle of their
            ASF limits (channels without limits: (-180, 180]).

        Returns
        -------
        values : np.ndarray [shape=(T, C)]
        """
        skel = self.skeleton
        s = np.asarray(series, dtype=np.float64)
        if s.ndim != 2 or s.shape[1] != self.n_series or len(s) < 1:
            raise ParameterError(f"series: expected shape (T, {self.n_series}), got {s.shape}")
        if not np.all(np.isfinite(s)):
            raise ParameterError("series: contains NaN or infinite values")
        x0 = _values(skel, np.asarray(initial_frame_values, dtype=np.float64)[None, :], "initial_frame_values")
        if wrap not in ("pm180", "limits"):
            raise ParameterError(f"wrap: expected 'pm180' or 'limits', got {wrap!r}")
        f = np.tile(self.carried_values, (len(s), 1))
        f[:, ~self.carried] = s
        col = self._root_columns()
        n_root = len(skel.root_order)
        _, rot0 = root_transform(skel, x0)
        yaw0 = heading(rot0)[0, 0]
        yaw = yaw0 + np.concatenate([[0.0], np.cumsum(f[1:, 3])])
        rot = axis_rotation("Y", yaw) @ axis_rotation("X", f[:, 4]) @ axis_rotation("Z", f[:, 5])
        ref = x0[0, [col["RX"], col["RY"], col["RZ"]]]
        euler = _root_euler(skel, rot, ref)
        a = np.deg2rad(yaw[:-1])
        c, sn = np.cos(a), np.sin(a)
        d = np.zeros((len(s), 2))
        d[1:, 0] = c * f[1:, 0] + sn * f[1:, 1]
        d[1:, 1] = -sn * f[1:, 0] + c * f[1:, 1]
        ground = x0[0, [col["TX"], col["TZ"]]] + np.cumsum(d, axis=0)
        out = np.zeros((len(s), skel.n_channels))
        out[:, col["TX"]], out[:, col["TZ"]] = ground[:, 0], ground[:, 1]
        out[:, col["TY"]] = f[:, 2]
        for k, ch in enumerate(("RX", "RY", "RZ")):
            out[:, col[ch]] = euler[:, k]
        out[:, n_root:] = f[:, len(ROOT_FEATURES) :]
        angles = skel.angle_channels()
        centre = _wrap_centres(skel) if wrap == "limits" else np.zeros(skel.n_channels)
        out[:, angles] = wrap_degrees(out[:, angles], centre[angles])
        return out


def _wrap_centres(skeleton: Skeleton) -> np.ndarray:
    lim = skeleton.channel_limits()
    finite = np.all(np.isfinite(lim), axis=1)
    centre = np.zeros(len(lim))
    centre[finite] = lim[finite].mean(axis=1)
    return centre


def clamp_to_limits(skeleton: Skeleton, values: ArrayLike, limits: ArrayLike | None = None) -> np.ndarray:
    """Clip every channel to its ASF ``limits`` (or to given ones).

    Angles with finite ASF limits are first wrapped to within 180° of the middle
    of their ASF range (so 350° meets limits (-20, 20) as -10°, not as 350°).

    Parameters
    ----------
    skeleton : Skeleton
    values : np.ndarray [shape=(T, C)]
    limits : np.ndarray [shape=(C, 2)], optional
        Clip to these (for example limits widened to what a take reaches)
        instead of the ASF's; the wrapping still follows the ASF's middles.

    Returns
    -------
    np.ndarray [shape=(T, C)]
        A new array; the root and dofs without limits are unchanged.
    """
    v = _values(skeleton, values).copy()
    lim = skeleton.channel_limits()
    finite = np.all(np.isfinite(lim), axis=1)
    ang = skeleton.angle_channels() & finite
    centre = _wrap_centres(skeleton)
    v[:, ang] = wrap_degrees(v[:, ang], centre[ang])
    if limits is not None:
        lim = np.asarray(limits, dtype=np.float64)
        if lim.shape != (skeleton.n_channels, 2):
            raise ParameterError(f"limits: expected shape ({skeleton.n_channels}, 2), got {lim.shape}")
    return np.clip(v, lim[:, 0], lim[:, 1])
