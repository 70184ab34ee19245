"""Sums and maxima over the colour channels, as numpy computes them but without its slow reduction.

A reduction over a last axis of length 3 (``x.sum(axis=-1)``, ``x.max(axis=-1)``)
runs numpy's general reduction loop once per pixel: on a (10, 12, 12, 3) float32
array 31 us for the sum and 63 us for the maximum, where the same operations
written as channel-by-channel adds take 5 us (measured on this project's 2-core
machine).  The renderer makes such reductions a few times for every patch it
places (the fade's channel difference, the cut's squared error, the mended
lines' steps), so they were a tenth of its time on a 64x64 colour clip.

The results are the same bytes as numpy's: its sum of three float32 channels is
``(x0 + x1) + x2`` (checked in ``tests/texture/test_channels.py``), and a maximum
is exact in any order.
"""

from __future__ import annotations

import numpy as np

__all__ = ["channel_max", "channel_mean", "channel_sum"]


def channel_sum(x: np.ndarray) -> np.ndarray:
    """``x.sum(axis=-1)`` [shape=x.shape[:-1]], added channel by channel in order.

    With one channel the result is a view of ``x``.
    """
    s = x[..., 0]
    for c in range(1, x.shape[-1]):
        s = s + x[..., c]
    return s


def channel_mean(x: np.ndarray) -> np.ndarray:
    """``x.mean(axis=-1)`` [shape=x.shape[:-1]] for floating ``x``: :func:`channel_sum` over the channel count."""
    n = x.shape[-1]
    return channel_sum(x) / n if n > 1 else x[..., 0].copy()


def channel_max(x: np.ndarray) -> np.ndarray:
    """``x.max(axis=-1, keepdims=True)`` [shape=x.shape[:-1] + (1,)]; with one channel, ``x`` itself."""
    if x.shape[-1] == 1:
        return x
    m = np.maximum(x[..., 0:1], x[..., 1:2])
    for c in range(2, x.shape[-1]):
        m = np.maximum(m, x[..., c : c + 1])  # (not out=m: slower on these small arrays)
    return m
