"""Keep the supporting foot in place when joint limits are clamped (:func:`keep_contacts`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from chaosynth import presets
from chaosynth.errors import ParameterError
from chaosynth.mocap.skeleton import Skeleton

__all__ = ["keep_contacts"]


def keep_contacts(
    skeleton: Skeleton,
    raw: np.ndarray,
    clamped: np.ndarray,
    *,
    softness: float = 0.01,
    leak: float = 0.6,
    fps: float = presets.MOCAP_FPS,
    feet: Sequence[str] | None = None,
) -> tuple[np.ndarray, float]:
    """Move the root so that clamping joint limits does not drag the supporting foot.

    Clamping a hip or an ankle to its ASF limits while that leg is on the
    ground moves the planted foot (the CMU walks exceed their hip limits at
    push-off by up to 9 degrees, which triples their foot skating).  Let
    ``d_f(t)`` be the displacement clamping gives foot ``f`` (unclamped minus
    clamped position).  The root shift follows the *changes* of the
    supporting foot's displacement, and relaxes back to zero::

        s(t) = a s(t-1) + sum_f w_f(t) (d_f(t) - d_f(t-1)),   a = exp(-1 / (leak fps))

    with ``w_f`` proportional to ``exp(-(h_f - h_min) / softness)`` of the
    feet's heights in the unclamped pose.  A planted foot so keeps its place
    while it bears the weight, a change of supporting foot moves nothing
    abruptly, and the relaxation (``leak`` seconds) keeps the walking speed.

    Parameters
    ----------
    skeleton : Skeleton
    raw, clamped : np.ndarray [shape=(T, C)]
        The same frames before and after :func:`clamp_to_limits`.
    softness : float
        Metres; how sharply the lower foot takes the weight.
    leak : float
        Seconds; time constant of the return of the shift to zero.
    fps : float
    feet : sequence of str, optional
        Joints whose position is kept; default the balls of the feet of
        :func:`~chaosynth.mocap.gait.find_feet` (skeletons without two feet
        are returned unchanged).

    Returns
    -------
    values : np.ndarray [shape=(T, C)]
        ``clamped`` with ``TX TY TZ`` corrected.
    max_shift : float
        Largest root shift, metres.
    """
    from chaosynth.mocap.gait import find_feet, foot_heights
    from chaosynth.mocap.kinematics import forward_kinematics, joint_names

    names = joint_names(skeleton)
    try:
        groups, balls = find_feet(skeleton)
    except ParameterError:
        return clamped, 0.0
    feet = balls if feet is None else tuple(feet)
    if len(raw) < 2 or not all(f in names for f in feet):
        return clamped, 0.0
    p_raw = forward_kinematics(skeleton, raw)
    p_cl = forward_kinematics(skeleton, clamped)
    h = foot_heights(p_raw, names, groups)  # (T, 2)
    w = np.exp(-(h - h.min(axis=1, keepdims=True)) / softness)
    w /= w.sum(axis=1, keepdims=True)
    idx = [names.index(f) for f in feet]
    disp = p_raw[:, idx] - p_cl[:, idx]  # (T, F, 3) metres, world
    inc = np.einsum("tf,tfk->tk", w[1:], np.diff(disp, axis=0))
    a = float(np.exp(-1.0 / (leak * fps)))
    shift = np.zeros((len(raw), 3))
    shift[0] = w[0] @ disp[0]
    for t in range(1, len(raw)):
        shift[t] = a * shift[t - 1] + inc[t - 1]
    out = clamped.copy()
    col = {ch: i for i, ch in enumerate(skeleton.root_order)}
    for k, ch in enumerate(("TX", "TY", "TZ")):
        out[:, col[ch]] += shift[:, k] / skeleton.units.metres_per_unit
    return out, float(np.linalg.norm(shift, axis=1).max())
