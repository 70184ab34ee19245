"""Pixel values: float frames to uint8, the one rounding rule of every output and figure."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["to_uint8"]


def to_uint8(frames: ArrayLike) -> np.ndarray:
    """Round to the nearest integer (halves to even) and clip to 0..255, as uint8.

    Parameters
    ----------
    frames : array_like
        Intensities on the 0..255 scale, any shape and numeric dtype.

    Returns
    -------
    np.ndarray
        Same shape, dtype uint8.

    Examples
    --------
    >>> to_uint8([-3.0, 0.5, 1.5, 254.6, 300.0]).tolist()
    [0, 0, 2, 255, 255]
    """
    out: np.ndarray = np.clip(np.rint(frames), 0, 255).astype(np.uint8)
    return out
