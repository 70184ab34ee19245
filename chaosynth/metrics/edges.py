"""Straight edges: axis-aligned edge runs of the synthesis against the source's.

The seam score (:func:`chaosynth.metrics.seam_score`) averages the gradient
over every frame, so a cut line that moves (the coherent renderer's grid
drifts a pixel a frame) spreads out and no longer stands out, while each frame
can still show pieces with straight sides.  This figure looks at single frames:
a strong edge (a step above the source's ``quantile`` of steps) that runs
straight along a pixel row (or column) for at least ``length`` pixels.  Natural
edges are rarely that straight along a pixel line; the edges of rectangular
pieces always are.  Measured (BENCHMARKS.md, "Straight edges"): on the HD flame
crop at 3x the per-patch kernel forecast (a checkerboard of blocks) scores
7.7, the ``video-texture`` baseline (whole source frames) 1.07, the source's
second half against its first 0.72.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.jsonsafe import jsonable
from chaosynth.metrics._common import _chunk, _luma, _same_frame_shape, _video
from chaosynth.validation import positive_int

__all__ = ["straight_edges"]

#: frames of the source sampled for the step thresholds (evenly spread)
THRESHOLD_FRAMES = 50


def _steps(g: np.ndarray, axis: int) -> np.ndarray:
    return np.abs(np.diff(g, axis=axis))


def _thresholds(s: np.ndarray, quantile: float) -> tuple[float, float]:
    """The source's ``quantile`` of |dy| and of |dx| (on at most THRESHOLD_FRAMES frames)."""
    idx = np.unique(np.linspace(0, s.shape[0] - 1, min(s.shape[0], THRESHOLD_FRAMES)).round().astype(np.int64))
    g = _luma(s[idx])
    return float(np.quantile(_steps(g, 1), quantile)), float(np.quantile(_steps(g, 2), quantile))


def _run_shares(v: np.ndarray, t_rows: float, t_cols: float, length: int) -> tuple[float, float]:
    """Shares of the frames' pixels on straight runs: along rows (|dy| edges), along columns (|dx| edges)."""
    from scipy import ndimage  # here: chaosynth.metrics.appearance is imported by the renderer, without scipy

    along_rows = np.ones((1, 1, length), bool)
    along_cols = np.ones((1, length, 1), bool)
    n_rows = n_cols = 0
    step = _chunk(v)
    for a in range(0, v.shape[0], step):
        g = _luma(v[a : a + step])
        n_rows += int(ndimage.binary_opening(_steps(g, 1) > t_rows, structure=along_rows).sum())
        n_cols += int(ndimage.binary_opening(_steps(g, 2) > t_cols, structure=along_cols).sum())
    t, h, w = v.shape[:3]
    return n_rows / (t * (h - 1) * w), n_cols / (t * h * (w - 1))


def straight_edges(
    source: ArrayLike,
    synth: ArrayLike,
    *,
    length: int | None = None,
    quantile: float = 0.9,
    floor: float = 0.1,
) -> dict:
    """How many more straight, axis-aligned edge runs the synthesis shows than the source.

    A pixel is on a run along the rows when its step ``|dy|`` to the pixel
    below is above the source's ``quantile`` of such steps, and so are the
    steps of at least ``length`` consecutive pixels of its row around it (a
    morphological opening of the strong steps); likewise along the columns
    with ``|dx|``.  For
    each direction, ``ratio = (share_synth + e) / (share_source + e)``, the
    shares of the frames' pixels on runs (over luma for colour) and ``e``
    ``floor`` times the mean of the source's two shares, and at least the
    share of one run of ``length`` pixels per frame, so a direction the source
    barely has does not turn a few runs into a large ratio.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
    synth : np.ndarray [shape=(T2, H, W[, C])]
        Same H, W and C.
    length : int, optional
        Shortest run counted; default ``max(4, round(min(H, W) / 12))`` (5 on
        64x64 frames, 16 on 192x192, 24 on 352x288).
    quantile : float
        The source's step quantile that makes an edge strong, in (0, 1).
    floor : float
        See above; >= 0 (0: no floor at all).

    Returns
    -------
    dict
        ``straight_edges``: the worse of the two ratios (1.0 = as many
        straight edges as the source), ``straight_edges_rows`` (horizontal
        edges), ``straight_edges_columns`` (vertical), ``straight_edges_length``
        and the four shares (``straight_share_source_rows`` and so on).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> src = rng.integers(0, 101, (4, 48, 48)).astype(np.uint8)
    >>> syn = src.copy()
    >>> syn[:, 10:30, 10:30] += 100  # a brighter square in every frame
    >>> straight_edges(src, syn)["straight_edges"] > 1.2
    True
    >>> straight_edges(src, src)["straight_edges"]
    1.0
    """
    s = _video(source, "source")
    y = _video(synth, "synth")
    _same_frame_shape(s, y, "source", "synth")
    h, w = s.shape[1:3]
    if h < 2 or w < 2:
        raise ParameterError(f"source: frames must be at least 2x2 pixels, got shape {s.shape[1:]}")
    n = max(4, round(min(h, w) / 12)) if length is None else positive_int(length, "length", minimum=2)
    q = float(quantile)
    if not (math.isfinite(q) and 0 < q < 1):
        raise ParameterError(f"quantile: must be in (0, 1), got {quantile!r}")
    f = float(floor)
    if not (math.isfinite(f) and f >= 0):
        raise ParameterError(f"floor: must be a finite number >= 0, got {floor!r}")
    t_rows, t_cols = _thresholds(s, q)
    src_rows, src_cols = _run_shares(s, t_rows, t_cols, n)
    syn_rows, syn_cols = _run_shares(y, t_rows, t_cols, n)
    e = max(f * (src_rows + src_cols) / 2, n / (h * w) if f > 0 else 0.0)  # at least one run per frame

    def ratio(a: float, b: float) -> float:
        if b + e == 0:
            return 1.0 if a == 0 else math.inf
        return (a + e) / (b + e)

    r_rows, r_cols = ratio(syn_rows, src_rows), ratio(syn_cols, src_cols)
    return jsonable(
        {
            "straight_edges": max(r_rows, r_cols),
            "straight_edges_rows": r_rows,
            "straight_edges_columns": r_cols,
            "straight_edges_length": int(n),
            "straight_share_source_rows": src_rows,
            "straight_share_source_columns": src_cols,
            "straight_share_synth_rows": syn_rows,
            "straight_share_synth_columns": syn_cols,
        }
    )
