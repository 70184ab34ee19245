"""Gait metrics on joint positions (metres, Y up, ground X–Z) for evaluating synthesised walks."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.periodicity import autocorrelation_period
from chaosynth.validation import positive_float

if TYPE_CHECKING:
    from chaosynth.mocap.skeleton import Skeleton

#: Joints forming each foot (ankle, ball, toe tip) of a CMU skeleton: left, right (:func:`find_feet` finds them).
FEET = (("ltibia", "lfoot", "ltoes"), ("rtibia", "rfoot", "rtoes"))


def find_feet(skeleton: Skeleton) -> tuple[tuple[tuple[str, str, str], ...], tuple[str, ...]]:
    """The feet of any skeleton, from its hierarchy: the lowest end effectors in the rest pose.

    The lowest leaf joint (all channels zero) is one toe tip; the other is the
    lowest leaf at least 5% of the skeleton's height away from it.  Each foot
    is its toe tip and the next two joints up the chain at distinct rest
    positions (zero-length bones skipped): ball and ankle.  The foot with the
    larger rest X comes first (left in CMU skeletons).

    Parameters
    ----------
    skeleton : Skeleton

    Returns
    -------
    feet : tuple of (ankle, ball, toe) names
        For :func:`foot_heights`; ``FEET`` for a CMU skeleton.
    balls : tuple of str
        For :func:`foot_skating`; ``('lfoot', 'rfoot')`` for a CMU skeleton.

    Raises
    ------
    ParameterError
        Fewer than two leaf chains of three distinct joints.
    """
    from chaosynth.mocap.kinematics import forward_kinematics, joint_names, parent_indices

    names = joint_names(skeleton)
    par = parent_indices(skeleton)
    rest = forward_kinematics(skeleton, np.zeros(skeleton.n_channels))
    height = float(np.ptp(rest[:, 1])) or 1.0
    has_child = np.zeros(len(names), bool)
    has_child[par[par >= 0]] = True

    def chain(j):
        out = [j]
        while len(out) < 3:
            p = int(par[out[-1]]) if out[-1] >= 0 else -1
            while p >= 0 and np.linalg.norm(rest[p] - rest[out[-1]]) < 1e-9 * max(height, 1.0):
                p = int(par[p])
            if p < 0:
                return None
            out.append(p)
        return out

    leaves = [j for j in np.argsort(rest[:, 1], kind="stable") if not has_child[j] and chain(j)]
    if len(leaves) < 2:
        raise ParameterError(f"skeleton {skeleton.source}: cannot find two feet (leaf chains of three joints)")
    a = leaves[0]
    far = [j for j in leaves[1:] if np.linalg.norm(rest[j] - rest[a]) > 0.05 * height]
    if not far:
        raise ParameterError(f"skeleton {skeleton.source}: cannot find two feet apart in the rest pose")
    pair = sorted([chain(a), chain(far[0])], key=lambda c: -rest[c[0], 0])
    feet = tuple(tuple(names[j] for j in reversed(c)) for c in pair)
    return feet, tuple(f[1] for f in feet)


def _positions(positions) -> np.ndarray:
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 3 or p.shape[2] != 3 or p.shape[0] < 1:
        raise ParameterError(f"positions: expected shape (T, J, 3), got {p.shape}")
    return p


def _groups(joint_names: Sequence[str], feet) -> list[list[int]]:
    names = list(joint_names)
    out = []
    for group in feet:
        group = (group,) if isinstance(group, str) else tuple(group)
        missing = [g for g in group if g not in names]
        if missing:
            raise ParameterError(f"feet: joints {missing} are not in joint_names")
        out.append([names.index(g) for g in group])
    return out


def foot_heights(
    positions: ArrayLike, joint_names: Sequence[str], feet: Sequence[str | Sequence[str]] = FEET
) -> np.ndarray:
    """Height of the lowest point of each foot.

    Parameters
    ----------
    positions : np.ndarray [shape=(T, J, 3)]
        From :func:`~chaosynth.mocap.skeleton.forward_kinematics` (metres, Y up).
    joint_names : sequence of str [length J]
    feet : sequence of (str or sequence of str)
        Joints of each foot; default left then right (ankle, ball, toe tip).

    Returns
    -------
    np.ndarray [shape=(T, len(feet))]
        Minimum Y over each foot's joints.
    """
    p = _positions(positions)
    if len(joint_names) != p.shape[1]:
        raise ParameterError(f"joint_names: {len(joint_names)} names for {p.shape[1]} joints")
    return np.stack([p[:, g, 1].min(axis=1) for g in _groups(joint_names, feet)], axis=1)


def gait_period(height_signal: ArrayLike, fps: float, *, min_period: float = 0.3, max_period: float = 3.0) -> float:
    """Dominant period of a signal from the highest autocorrelation peak (:mod:`chaosynth.periodicity`).

    Pass one foot's height (:func:`foot_heights` column) to get the stride
    period; both feet together give the step period (half of it).

    Parameters
    ----------
    height_signal : np.ndarray [shape=(T,)] or [shape=(T, k)]
        With several columns their normalised autocorrelations are averaged.
    fps : float
    min_period, max_period : float
        Seconds; the peak is searched between these lags.

    Returns
    -------
    float
        Period in seconds (parabolic interpolation between lags), or ``nan``
        when the autocorrelation has no positive peak in the range.
    """
    return autocorrelation_period(
        height_signal, fps, min_period=min_period, max_period=max_period, name="height_signal"
    )


def forward_speed(positions: ArrayLike, fps: float, *, joint: int = 0) -> float:
    """Net horizontal speed of a joint (default the root) over the clip, in m/s.

    Straight-line distance between the first and last frame on the X–Z plane
    divided by the duration (under-estimates the path speed of curved walks).

    Parameters
    ----------
    positions : np.ndarray [shape=(T, J, 3)]
    fps : float
    joint : int
    """
    fps = positive_float(fps, "fps")
    p = _positions(positions)
    if len(p) < 2:
        raise ParameterError("positions: needs at least 2 frames")
    d = p[-1, joint, [0, 2]] - p[0, joint, [0, 2]]
    return float(np.hypot(*d) * fps / (len(p) - 1))


def foot_skating(
    positions: ArrayLike,
    joint_names: Sequence[str],
    fps: float,
    *,
    feet: Sequence[str | Sequence[str]] = ("lfoot", "rfoot"),
    contact: float = 0.02,
    window: float = 1.0,
) -> float:
    """Mean horizontal speed (m/s) of foot joints while they are on the ground.

    A joint is in contact on frames where its height is within ``contact``
    metres of its lowest height over a centred window of ``window`` seconds
    (a local floor: the CMU floors are tilted by about 1°, so a clip-wide
    minimum would miss the plants at one end).  Horizontal velocity is the
    central difference of X and Z.  All contact frames of all listed joints
    are pooled.  The default joints are the balls of the feet; the real walk
    07_01 gives about 0.12 m/s, a sliding synthetic walk much more.

    Parameters
    ----------
    positions : np.ndarray [shape=(T, J, 3)]
    joint_names : sequence of str [length J]
    fps : float
    feet : sequence of (str or sequence of str)
    contact : float
        Metres above the local minimum height.
    window : float
        Seconds.
    """
    fps = positive_float(fps, "fps")
    contact = positive_float(contact, "contact")
    window = positive_float(window, "window")
    p = _positions(positions)
    if len(p) < 3:
        raise ParameterError("positions: needs at least 3 frames")
    idx = sorted({i for g in _groups(joint_names, feet) for i in g})
    q = p[:, idx]
    speed = np.linalg.norm(np.gradient(q[..., [0, 2]], axis=0), axis=-1) * fps
    h = q[..., 1]
    half = max(1, int(round(window * fps / 2)))
    padded = np.pad(h, ((half, half), (0, 0)), mode="edge")
    floor = sliding_window_view(padded, 2 * half + 1, axis=0).min(axis=-1)
    mask = h <= floor + contact
    return float(speed[mask].mean())
