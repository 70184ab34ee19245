"""Post-processing of a synthesised continuation: blend the loop seams, plant the feet.

The iterated kernel model loops through the recorded strides; where it jumps
back (the loop point) a channel can change faster in one frame than anywhere
in the recording, and a foot on the ground can slide a little.

* :func:`blend_seams` works on the encoded series (velocities and unwrapped
  angles, :class:`~chaosynth.mocap.motion.MotionEncoding`): at a frame where
  a channel changes by more than ``limit`` times the recording's largest
  frame-to-frame change of that channel, the part of the step beyond that
  is taken out and given back over the next ``width`` frames (a
  raised-cosine decay), so the series returns to the model's own path.
* :func:`plant_feet` works on the decoded values: it moves the root on the
  ground plane against the horizontal velocity of the foot that bears the
  weight (the lower ball of the feet, weighted as in
  :func:`~chaosynth.mocap.pipeline.keep_contacts`), so that a planted foot
  stays in place; frames up to ``start`` are not touched.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from chaosynth.errors import ParameterError
from chaosynth.presets import MOCAP_FPS

if TYPE_CHECKING:
    from chaosynth.mocap.skeleton import Skeleton

#: Seam blending defaults: steps above this multiple of the recording's largest per-frame change are
#: blended, over this many seconds.
SEAM_LIMIT = 1.0
SEAM_SECONDS = 0.25


def blend_seams(
    series: np.ndarray, start: int, reference: np.ndarray, *, limit: float = SEAM_LIMIT, width: int = 30
) -> tuple[np.ndarray, int]:
    """Blend steps of the frames after ``start`` that exceed the recording's.

    Parameters
    ----------
    series : np.ndarray [shape=(N, K)]
        Recording rows ``0..start`` then the continuation.
    start : int
        Last recorded row (never changed).
    reference : np.ndarray [shape=(T, K)]
        The recording's series; its largest ``|diff|`` per channel is the yardstick.
    limit : float
    width : int
        Frames over which a removed step is given back.

    Returns
    -------
    series : np.ndarray [shape=(N, K)]
        A blended copy.
    n_blended : int
        How many (frame, channel) steps were blended.
    """
    x = np.array(series, dtype=np.float64)
    ref = np.asarray(reference, dtype=np.float64)
    if x.ndim != 2 or ref.ndim != 2 or ref.shape[1] != x.shape[1]:
        raise ParameterError(f"series, reference: expected (N, K) and (T, K), got {x.shape}, {ref.shape}")
    if not 1 <= start < len(x):
        return x, 0
    width = max(1, int(width))
    cap = limit * np.abs(np.diff(ref, axis=0)).max(axis=0)
    cap = np.where(cap > 0, cap, np.inf)
    k = np.arange(width)
    decay = 0.5 * (1.0 + np.cos(np.pi * k / width))  # 1 at the seam, -> 0
    n = 0
    for t in range(start + 1, len(x)):
        step = x[t] - x[t - 1]
        over = np.abs(step) > cap
        if not over.any():
            continue
        excess = step - np.clip(step, -cap, cap)
        m = min(width, len(x) - t)
        x[t : t + m] -= decay[:m, None] * excess[None, :]
        n += int(over.sum())
    return x, n


def plant_feet(
    skeleton: Skeleton,
    values: np.ndarray,
    start: int,
    *,
    fps: float = MOCAP_FPS,
    softness: float = 0.005,
    contact: float = 0.02,
    gain: float = 1.0,
    keep_speed: bool = True,
) -> tuple[np.ndarray, float]:
    """Move the root so the supporting foot does not slide on the frames after ``start``.

    With ``b_f(t)`` the horizontal position of the ball of foot ``f`` and
    ``w_f(t)`` its share of the weight (``exp(-(h_f - h_min) / softness)``,
    normalised), the root's ground displacement of frame ``t`` is reduced by
    ``gain * sum_f w_f(t) (b_f(t) - b_f(t-1))``, accumulated over the frames.

    Parameters
    ----------
    skeleton : Skeleton
    values : np.ndarray [shape=(N, C)]
    start : int
    fps : float
        Unused (kept for symmetry with :func:`~chaosynth.mocap.pipeline.keep_contacts`).
    softness : float
        Metres.
    gain : float
        1 cancels the weighted foot's slide fully.

    Returns
    -------
    values : np.ndarray [shape=(N, C)]
    max_shift : float
        Largest accumulated root shift, metres.
    """
    from chaosynth.mocap.gait import find_feet
    from chaosynth.mocap.kinematics import forward_kinematics, joint_names

    v = np.array(values, dtype=np.float64)
    if len(v) - start < 2:
        return v, 0.0
    try:
        groups, balls = find_feet(skeleton)
    except ParameterError:
        return v, 0.0
    names = joint_names(skeleton)
    seg = v[start:]
    pos = forward_kinematics(skeleton, seg)
    idx = [names.index(b) for b in balls]
    hb = pos[:, idx, 1]
    # contact weight of each ball: near its local floor (lowest height within +-0.5 s), as gait.foot_skating
    from numpy.lib.stride_tricks import sliding_window_view

    half = max(1, int(round(0.5 * fps)))
    full = np.concatenate([forward_kinematics(skeleton, v[max(0, start - half) : start])[:, idx, 1], hb])
    padded = np.pad(full, ((half, half), (0, 0)), mode="edge")
    floor = sliding_window_view(padded, 2 * half + 1, axis=0).min(axis=-1)[len(full) - len(hb) :]
    w = np.exp(-np.maximum(hb - floor - contact, 0.0) / softness)
    w = w / np.maximum(w.sum(axis=1, keepdims=True), 1.0)
    ball = pos[:, idx][:, :, [0, 2]]  # (S, 2 feet, XZ) metres
    slide = np.einsum("tf,tfk->tk", 0.5 * (w[1:] + w[:-1]), np.diff(ball, axis=0))
    if keep_speed and len(slide) > 2:
        # take out only the slide's variation about its mean over +-0.5 s, so the walking speed stays
        slide = slide - _centred_mean(slide, half)
    shift = -gain * np.cumsum(slide, axis=0)
    col = {ch: i for i, ch in enumerate(skeleton.root_order)}
    mpu = skeleton.units.metres_per_unit
    v[start + 1 :, col["TX"]] += shift[:, 0] / mpu
    v[start + 1 :, col["TZ"]] += shift[:, 1] / mpu
    return v, float(np.linalg.norm(shift, axis=1).max()) if len(shift) else 0.0


#: Band of continuation / recording standard deviation outside which :func:`match_spread` rescales a channel.
SPREAD_BAND = (0.85, 1.15)


def match_spread(
    series: np.ndarray,
    start: int,
    reference: np.ndarray,
    *,
    band: tuple[float, float] = SPREAD_BAND,
    min_frames: int = 0,
) -> tuple[np.ndarray, list[int]]:
    """Bring each channel's spread over the continuation back into ``band`` times the recording's.

    Averaging ``k`` neighbours shrinks irregular channels (a hip's yaw that
    spikes in a few strides) and a levelled channel may wander; a channel
    whose continuation (rows after ``start``) has a standard deviation
    below ``band[0]`` or above ``band[1]`` times the reference's has its
    deviations about the continuation's mean scaled to the nearer bound.

    Parameters
    ----------
    series : np.ndarray [shape=(N, K)]
    start : int
    reference : np.ndarray [shape=(T, K)]
    band : (float, float)
    min_frames : int
        Continuations shorter than this are returned unchanged.

    Returns
    -------
    series : np.ndarray [shape=(N, K)]
    rescaled : list of int
        Channels rescaled.
    """
    x = np.array(series, dtype=np.float64)
    cont = x[start + 1 :]
    if len(cont) < max(2, min_frames):
        return x, []
    sd_ref = np.asarray(reference, dtype=np.float64).std(axis=0)
    sd = cont.std(axis=0)
    ok = (sd_ref > 0) & (sd > 0)
    ratio = np.where(ok, sd / np.where(ok, sd_ref, 1.0), 1.0)
    lo, hi = band
    scale = np.where(ratio < lo, lo / ratio, np.where(ratio > hi, hi / ratio, 1.0))
    picked = np.flatnonzero(scale != 1.0)
    if len(picked):
        mean = cont.mean(axis=0)
        x[start + 1 :, picked] = mean[picked] + (cont[:, picked] - mean[picked]) * scale[picked]
    return x, [int(i) for i in picked]


def _centred_mean(x: np.ndarray, half: int) -> np.ndarray:
    """Mean of ``x [shape=(T, K)]`` over rows ``t - half .. t + half`` (windows cut at the ends)."""
    c = np.vstack([np.zeros((1, x.shape[1])), np.cumsum(x, axis=0)])
    t = np.arange(len(x))
    lo = np.maximum(t - half, 0)
    hi = np.minimum(t + half + 1, len(x))
    return (c[hi] - c[lo]) / (hi - lo)[:, None]
