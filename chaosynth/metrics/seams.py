"""Patch-grid border lines and how much they stand out (seam ratio)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.metrics._common import _chunk, _diffable, _ratio, _same_frame_shape, _video
from chaosynth.validation import positive_int

__all__ = ["grid_borders", "seam_ratio", "seam_ratio_change"]


def grid_borders(size: int, patch: int, stride: int | None = None, offset: int = 0) -> list[int]:
    """Border lines of a patch grid along one axis.

    Patch k covers ``[offset + k*stride, offset + k*stride + patch)``.  Its own
    region (the pixels it alone decides) ends where the next one's starts: for a
    tiling (``stride == patch``) at the next patch's first pixel; for overlapping
    patches in the middle of the overlap, ``start_{k+1} + (patch - stride) // 2``.
    The first patch's start and the last patch's end are borders too when they
    fall inside the image.  Other blending rules: pass explicit positions to
    :func:`seam_ratio`.

    Parameters
    ----------
    size : int
        Image size along the axis (W for columns, H for rows).
    patch : int
        Patch size.
    stride : int or None
        Step between patch starts (default ``patch``).
    offset : int
        Start of the first patch.

    Returns
    -------
    list of int
        Positions x in 1..size-1; x is the line between pixels x-1 and x.
    """
    size = positive_int(size, "size")
    patch = positive_int(patch, "patch")
    stride = patch if stride is None else positive_int(stride, "stride")
    try:
        offset = int(offset)
    except (TypeError, ValueError):
        raise ParameterError(f"offset: expected an integer, got {offset!r}") from None
    if offset < 0:
        raise ParameterError(f"offset: must be >= 0, got {offset}")
    starts = list(range(offset, size, stride))
    lines = set()
    if starts:
        lines.add(starts[0])
        lines.add(starts[-1] + patch)
    for nxt in starts[1:]:
        lines.add(nxt + (patch - stride) // 2)
    return sorted(x for x in lines if 0 < x < size)


def _border_list(values, name: str, size: int) -> np.ndarray:
    try:
        arr = np.unique(np.asarray(list(values), dtype=np.int64))
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected a list of integer positions, got {values!r}") from None
    if arr.size and (arr.min() < 1 or arr.max() > size - 1):
        raise ParameterError(
            f"{name}: positions must lie in 1..{size - 1} (line between pixels x-1 and x), got {arr.tolist()}"
        )
    return arr


def _seam_sums(v: np.ndarray, xs: np.ndarray, ys: np.ndarray):
    """(border sum, border count, total sum, total count) of |spatial gradients|."""
    step = _chunk(v)
    bsum = tsum = 0.0
    bcnt = tcnt = 0
    for i in range(0, v.shape[0], step):
        c = _diffable(v, i, i + step)
        acc = np.float64 if c.dtype == np.float64 else np.int64
        gx = np.abs(np.diff(c, axis=2))  # (t, H, W-1, C): index j = line x = j + 1
        gy = np.abs(np.diff(c, axis=1))  # (t, H-1, W, C)
        tsum += float(gx.sum(dtype=acc)) + float(gy.sum(dtype=acc))
        tcnt += gx.size + gy.size
        if xs.size:
            sel = gx[:, :, xs - 1]
            bsum += float(sel.sum(dtype=acc))
            bcnt += sel.size
        if ys.size:
            sel = gy[:, ys - 1]
            bsum += float(sel.sum(dtype=acc))
            bcnt += sel.size
    return bsum, bcnt, tsum, tcnt


def seam_ratio(
    video: ArrayLike,
    patch: int | None = None,
    stride: int | None = None,
    offset: int | tuple[int, int] = 0,
    *,
    xs: Sequence[int] | None = None,
    ys: Sequence[int] | None = None,
) -> float:
    """Mean |gradient| across patch-border lines over the mean |gradient| elsewhere.

    Parameters
    ----------
    video : np.ndarray [shape=(T, H, W[, C])]
    patch, stride, offset : int
        Patch grid (see :func:`grid_borders`); ``offset`` may be ``(oy, ox)``.
    xs, ys : sequence of int
        Explicit border lines instead of a grid: ``x`` is the line between pixel
        columns x-1 and x (across it the horizontal difference is taken), ``y``
        likewise for rows.  Either may be empty.

    Returns
    -------
    float
        ~1 when borders look like the rest of the frame; > 1 when the grid shows.
        Only the difference across each line counts (horizontal differences at
        the x lines, vertical at the y lines); "elsewhere" is every other
        horizontal and vertical neighbour difference.
    """
    v = _video(video, "video")
    _, h, w, _ = v.shape
    if xs is None and ys is None:
        if patch is None:
            raise ParameterError("seam_ratio: give either patch (and stride/offset) or xs/ys border positions")
        if np.ndim(offset) == 0:
            oy = ox = cast(int, offset)
        else:
            oy, ox = cast("tuple[int, int]", offset)
        xs = grid_borders(w, patch, stride, ox)
        ys = grid_borders(h, patch, stride, oy)
    bx = _border_list([] if xs is None else xs, "xs", w)
    by = _border_list([] if ys is None else ys, "ys", h)
    if bx.size == 0 and by.size == 0:
        raise ParameterError(f"seam_ratio: no border line inside the {w}x{h} frame")
    bsum, bcnt, tsum, tcnt = _seam_sums(v, bx, by)
    if tcnt == bcnt:
        raise ParameterError("seam_ratio: every line is a border; nothing left to compare with")
    return _ratio(bsum / bcnt, (tsum - bsum) / (tcnt - bcnt))


def seam_ratio_change(
    source: ArrayLike,
    output: ArrayLike,
    xs: Sequence[int] | None = None,
    ys: Sequence[int] | None = None,
    *,
    patch: int | None = None,
    stride: int | None = None,
    offset: int | tuple[int, int] = 0,
) -> float:
    """``seam_ratio(output) / seam_ratio(source) - 1`` on the same border lines.

    Parameters
    ----------
    source, output : np.ndarray [shape=(T, H, W[, C])]
        Same H and W.
    xs, ys : sequence of int
        Border lines (see :func:`seam_ratio`), or give ``patch``/``stride``/``offset``.

    Returns
    -------
    float
        0 when the output's borders stand out no more than the same lines of the
        source; callers check it within +-0.15.
    """
    s = _video(source, "source")
    o = _video(output, "output")
    _same_frame_shape(s, o, "source", "output")
    return (
        seam_ratio(o, patch=patch, stride=stride, offset=offset, xs=xs, ys=ys)
        / seam_ratio(s, patch=patch, stride=stride, offset=offset, xs=xs, ys=ys)
        - 1.0
    )
