"""Joint limits of a synthesis: the ASF limits, or those widened to the range the recording reaches.

:data:`LIMITS` are the modes of :func:`chaosynth.mocap.pipeline.synthesize_motion`
(``limits=``): ``"observed"`` (the default, :data:`DEFAULT_LIMITS`) clamps the
continuation to :func:`observed_limits`, ``"asf"`` every frame to the ASF limits
(:func:`chaosynth.mocap.motion.clamp_to_limits`), ``"none"`` nothing.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.mocap.motion import clamp_to_limits
from chaosynth.mocap.rotations import wrap_degrees
from chaosynth.mocap.skeleton import Skeleton

__all__ = ["LIMITS", "DEFAULT_LIMITS", "observed_limits", "clamp_to"]

LIMITS = ("observed", "asf", "none")

#: Default joint-limit mode: the recording verbatim, the continuation within the range it reached.
DEFAULT_LIMITS = "observed"


def observed_limits(skeleton: Skeleton, values: ArrayLike) -> np.ndarray:
    """ASF limits widened to the range ``values`` reach (angles wrapped as :func:`clamp_to_limits` does).

    Returns
    -------
    np.ndarray [shape=(C, 2)]
    """
    v = np.asarray(values, dtype=np.float64)
    lim = skeleton.channel_limits().copy()
    finite = np.all(np.isfinite(lim), axis=1)
    ang = skeleton.angle_channels() & finite
    w = v.copy()
    centre = lim[ang].mean(axis=1)
    w[:, ang] = wrap_degrees(w[:, ang], centre)
    lim[finite, 0] = np.minimum(lim[finite, 0], w[:, finite].min(axis=0))
    lim[finite, 1] = np.maximum(lim[finite, 1], w[:, finite].max(axis=0))
    return lim


def clamp_to(skeleton: Skeleton, values: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """:func:`clamp_to_limits` with given ``limits [shape=(C, 2)]`` (angles wrapped about the ASF middles)."""
    return clamp_to_limits(skeleton, values, limits)
