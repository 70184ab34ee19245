"""Joining patches of different source moments: minimum-error cuts and a two-band blend.

Two patches showing different moments never agree exactly where they overlap.
Feathering the whole overlap double-exposes the two moments (the grain and
blur of the old renderer); a hard cut shows a line.  As in image quilting
(Efros & Freeman 2001) and graph-cut textures (Kwatra et al. 2003), the new
patch is joined along the path of least squared difference through the
overlap (:func:`min_cut`, dynamic programming), softened by a pixel
(:func:`cut_mask`).  What remains is a difference in brightness across the
cut, and the cut's own step.  On strips (flames) the renderer removes both
in the gradient domain, as graph-cut textures and per-pixel video loops
(Liao et al. 2013) do: the frame whose gradients are the shown moments' own,
blended as the cuts blend them, and whose values stay near the composite
(:func:`screened_poisson`, with :func:`piece_gradients`), so that a join's
step is spread over tens of pixels, under the texture's own gradients.  On
square patches it keeps the low frequencies of a fully feathered composite
(:func:`feather_weights`: out = cut + lowpass(feathered - cut)), which mends
the brightness but keeps the step: there the gradient-domain join spread the
flag crop's straight stripe edges (BENCHMARKS.md, "Joins in the gradient
domain").
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from chaosynth.errors import ParameterError
from chaosynth.texture.channels import channel_mean, channel_sum

__all__ = [
    "blur_matrix",
    "cut_mask",
    "feather_weights",
    "mend_lines",
    "min_cut",
    "piece_gradients",
    "screened_poisson",
    "smooth_cut",
]


def min_cut(err: np.ndarray) -> np.ndarray:
    """Top-to-bottom path of least total ``err`` moving at most one column per row.

    Parameters
    ----------
    err : np.ndarray [shape=(h, w)]

    Returns
    -------
    np.ndarray [shape=(h,)] int
        The path's column in every row (ties go to the leftmost column).
    """
    h, w = err.shape
    cost = np.full((h, w + 2), np.inf)
    cost[:, 1:-1] = err
    for y in range(1, h):
        prev = cost[y - 1]
        cost[y, 1:-1] += np.minimum(np.minimum(prev[:-2], prev[1:-1]), prev[2:])
    cut = np.empty(h, np.int64)
    x = int(np.argmin(cost[-1, 1:-1]))
    cut[-1] = x
    for y in range(h - 1, 0, -1):  # back along the cheapest predecessor (padded index x + 1 +- 1)
        row = cost[y - 1]
        x = x - 1 + int(np.argmin(row[x : x + 3]))
        cut[y - 1] = x
    return cut


@lru_cache(maxsize=256)
def blur_matrix(n: int, sigma: float) -> np.ndarray:
    """The Gaussian blur of ``n`` samples as a matrix [shape=(n, n)] float32: ``blur_matrix(h, s) @ x``.

    The kernel and the replicated border of ``cv2.GaussianBlur`` on float32
    (``round(8 sigma + 1) | 1`` taps).  On the patches' small arrays one
    matrix product takes 5 us where ``cv2.GaussianBlur`` takes 19 us, most
    of it setting up its filter (the cuts and their softening were a quarter
    of the renderer's time on 352x288 clips); the results agree within 3e-7
    of the mask's range.
    """
    import cv2

    taps = int(round(sigma * 8 + 1)) | 1
    k = cv2.getGaussianKernel(taps, sigma, cv2.CV_64F)[:, 0]
    r = taps // 2
    m = np.zeros((n, n))
    cols = np.clip(np.arange(n)[:, None] + np.arange(-r, r + 1)[None, :], 0, n - 1)
    np.add.at(m, (np.repeat(np.arange(n), taps), cols.ravel()), np.tile(k, n))
    return m.astype(np.float32)


def smooth_cut(err: np.ndarray, *, sigma: float = 2.0) -> np.ndarray:
    """A low-error top-to-bottom path without a row loop: per row, the least error after smoothing.

    The error is smoothed down the path (Gaussian ``sigma`` rows) so that the
    chosen column moves little from row to row; the path is not guaranteed to
    be connected like :func:`min_cut`'s, which costs a Python loop over rows
    and over the back-track (measured: 0.44 ms per patch and frame, a third of
    the renderer's time on the flag crop).  The softened mask hides the odd
    step.

    Parameters
    ----------
    err : np.ndarray [shape=(h, w)]
    sigma : float

    Returns
    -------
    np.ndarray [shape=(h,)] int
    """
    e = np.asarray(err, dtype=np.float32)
    if e.shape[0] > 1 and sigma > 0:
        e = blur_matrix(e.shape[0], float(sigma)) @ e
    return np.argmin(e, axis=1).astype(np.int64)


def cut_mask(
    new: np.ndarray,
    old: np.ndarray,
    placed: np.ndarray,
    *,
    soften: float = 1.0,
    exact: bool = True,
    feather_err: float = 0.0,
    above: bool = True,
) -> np.ndarray:
    """Weight of ``new`` per pixel when it is laid over ``old``.

    Parameters
    ----------
    new, old : np.ndarray [shape=(h, w, C)] float
        The incoming patch and what the canvas holds under it.
    placed : np.ndarray [shape=(h, w)] bool
        Pixels already placed (the left band, the top band, or both).
    soften : float
        Gaussian sigma (pixels) of the softened cut; 0 for a hard cut.
    exact : bool
        :func:`min_cut` (dynamic programming), or the faster :func:`smooth_cut`.
    feather_err : float
        Where the error on the cut (per pixel and channel, smoothed along it)
        exceeds this, the cut goes over to a linear ramp across the whole band,
        fully at twice it (no cut has a good place to go there); 0: never.
    above : bool
        Whether anything can be placed above the patch; ``False`` (a strip of
        the frame's full height): only the left band is cut, even where the
        left band covers the whole patch (a sliver at the frame's edge).

    Returns
    -------
    np.ndarray [shape=(h, w)] float32
        1 where nothing is placed; across each band, 0 on the placed side of
        the minimum-error path and 1 beyond it.
    """
    h, w = placed.shape
    if not placed.any():
        return np.ones((h, w), np.float32)
    # the bands: leading rows with placed pixels in the right half (what the upper patches
    # left), leading columns with placed pixels in the lower half (what the left patch left)
    top = _leading(np.asarray(placed[:, w // 2 :].any(axis=1))) if above else 0
    left = _leading(np.asarray(placed[h // 2 :, :].any(axis=0)))
    cutter = min_cut if exact else smooth_cut
    thr = feather_err * new.shape[-1] if feather_err > 0 else 0.0
    alpha = None
    if left > 0:  # the error only where a band needs it
        alpha = _band(_sq_err(new[:, :left], old[:, :left]), cutter, w, thr)
    if top > 0:
        band = _band(_sq_err(new[:top], old[:top]).T, cutter, h, thr).T
        alpha = np.ascontiguousarray(band) if alpha is None else alpha * band
    if alpha is None:
        alpha = np.ones((h, w), np.float32)
    if top < h and left < w:  # placed pixels in neither band (odd shapes at the frame's edges): keep them
        outside = placed[top:, left:]
        if outside.any():
            alpha[top:, left:][outside] = 0.0
    if soften > 0:
        alpha = blur_matrix(h, float(soften)) @ alpha @ blur_matrix(w, float(soften)).T
    np.copyto(alpha, np.float32(1.0), where=~placed)
    return alpha


def _sq_err(new: np.ndarray, old: np.ndarray) -> np.ndarray:
    """Squared difference summed over the channels [shape=(h, w)]."""
    d = (new - old) ** 2
    return channel_sum(d)


def _band(err: np.ndarray, cutter, n: int, thr: float) -> np.ndarray:
    """Weight of the new patch [shape=(rows, n)] across a band ``err`` [shape=(rows, width)] cut by ``cutter``."""
    cut = cutter(err)
    step = _steps(n)[cut + 1]  # = (np.arange(n)[None, :] > cut[:, None]).astype(np.float32), one gather
    if thr <= 0:
        return step
    import cv2

    e = err[np.arange(err.shape[0]), cut].astype(np.float32)[:, None]
    if e.shape[0] > 1:  # cv2, not blur_matrix: a constant error must stay exactly at the threshold (a pure step)
        e = cv2.GaussianBlur(e, (1, 0), sigmaX=0.5, sigmaY=max(1.0, err.shape[1] / 2), borderType=cv2.BORDER_REPLICATE)
    f = np.clip(e.reshape(-1, 1) / thr - 1.0, 0.0, 1.0)
    # a band over the whole patch (a sliver at the frame's edge) keeps what is placed instead
    ramp = np.minimum((np.arange(n, dtype=np.float32) + 0.5) / err.shape[1], 1.0)[None, :] if err.shape[1] < n else 0.0
    return (1 - f) * step + f * ramp


@lru_cache(maxsize=64)
def _steps(n: int) -> np.ndarray:
    """Row ``j`` [shape=(n + 1, n)] float32: 1 beyond column ``j - 1``, 0 up to it (the cut at ``j - 1``)."""
    steps = np.arange(n)[None, :] > np.arange(-1, n)[:, None]
    steps = steps.astype(np.float32)
    steps.flags.writeable = False
    return steps


def _leading(flags: np.ndarray) -> int:
    """Length of the leading run of True in a 1-D bool array."""
    if flags.size == 0:
        return 0
    first_false = int(np.argmin(flags))  # argmin of a bool array: the first False (0 if all are True)
    return first_false if first_false or not flags[0] else int(flags.size)


def feather_weights(h: int, w: int, overlap: int) -> np.ndarray:
    """Separable linear ramps over ``overlap`` pixels at each side [shape=(h, w, 1)] float32."""

    def ramp(n: int) -> np.ndarray:
        r = np.minimum(np.arange(1, n + 1), np.arange(n, 0, -1)).astype(np.float32)
        return np.minimum(r / max(1, overlap), 1.0)

    return (ramp(h)[:, None] * ramp(w)[None, :])[..., None]


def mend_lines(
    canvas: np.ndarray,
    smooth: np.ndarray,
    columns: list[int],
    rows: list[int],
    *,
    half: int = 3,
    ratio: float = 3.0,
    floor: float = 6.0,
) -> np.ndarray:
    """``canvas`` with straight steps along the given lines blended into ``smooth``.

    A patch ends in a straight line; where a later patch keeps what was placed
    beside that line (above its own cut, in the corner of two overlaps), the
    step between two moments stays as a short straight edge (HD flame crop:
    a step of 77 grey levels over 20 rows at a patch's right end).  Along
    each line x (between columns x - 1 and x), a row whose step across it is
    above ``ratio`` times the steps beside it (plus ``floor``) is blended
    into ``smooth`` (the feathered composite, which has no such step) over
    ``half`` pixels either side, fully at the line; the same for rows.

    Parameters
    ----------
    canvas, smooth : np.ndarray [shape=(H, W, C)] float32
    columns, rows : list of int
        Lines: x between columns x - 1 and x; y between rows y - 1 and y.
    half : int
    ratio, floor : float

    Returns
    -------
    np.ndarray [shape=(H, W, C)] float32
        ``canvas``, changed in place.
    """
    _mend_columns(canvas, smooth, sorted(set(columns)), half, ratio, floor)
    _mend_columns(canvas.transpose(1, 0, 2), smooth.transpose(1, 0, 2), sorted(set(rows)), half, ratio, floor)
    return canvas


def _mend_columns(c: np.ndarray, s: np.ndarray, lines: list[int], half: int, ratio: float, floor: float) -> None:
    """:func:`mend_lines` along vertical lines (``c``, ``s`` may be transposed views)."""
    import cv2

    n = c.shape[1]
    xs = np.array([x for x in lines if 2 <= x <= n - 2], np.int64)
    if xs.size == 0:
        return

    def steps(at: np.ndarray) -> np.ndarray:  # the step between columns at - 1 and at, per row
        return channel_mean(np.abs(c[:, at] - c[:, at - 1]))

    step, beside = steps(xs), 0.5 * (steps(xs - 1) + steps(xs + 1))
    bad = (step > ratio * beside + floor).astype(np.float32)
    if not bad.any():
        return
    spread = cv2.GaussianBlur(bad, (1, 0), sigmaX=0.5, sigmaY=2.0, borderType=cv2.BORDER_REPLICATE)
    m = np.minimum(np.maximum(bad, spread.reshape(bad.shape) * 2.0), 1.0)
    ramp = (1.0 - np.abs(np.arange(-half, half) + 0.5) / half).astype(np.float32)
    for j in np.flatnonzero(m.any(axis=0)):  # one line at a time: lines closer than 2 * half share columns
        x, rows = int(xs[j]), np.flatnonzero(m[:, j] > 0)
        r0, r1 = int(rows[0]), int(rows[-1]) + 1  # rows between with m = 0 get weight 0: unchanged
        c0, c1 = max(0, x - half), min(n, x + half)
        w = (m[r0:r1, j][:, None] * ramp[c0 - (x - half) : c1 - (x - half)][None, :])[..., None]
        c[r0:r1, c0:c1] = (1.0 - w) * c[r0:r1, c0:c1] + w * s[r0:r1, c0:c1]


def piece_gradients(ext: np.ndarray, h: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    """Forward differences of a patch, from the patch and the pixel beyond each edge.

    Parameters
    ----------
    ext : np.ndarray [shape=(h or h + 1, w or w + 1, C)] float32
        The patch with one more row and column where the frame has them.
    h, w : int
        The patch's own size.

    Returns
    -------
    gx, gy : np.ndarray [shape=(h, w, C)] float32
        ``gx[y, x] = ext[y, x + 1] - ext[y, x]`` and ``gy[y, x] = ext[y + 1, x] - ext[y, x]``;
        0 where the pixel beyond is outside the frame (no pair there).
    """
    if ext.shape[0] not in (h, h + 1) or ext.shape[1] not in (w, w + 1):
        raise ParameterError(f"ext: expected {h} or {h + 1} rows and {w} or {w + 1} columns, got shape {ext.shape}")
    gx = np.zeros((h, w) + ext.shape[2:], np.float32)
    gy = np.zeros_like(gx)
    dx = np.diff(ext[:h], axis=1)
    gx[:, : dx.shape[1]] = dx[:, :w]
    dy = np.diff(ext[:, :w], axis=0)
    gy[: dy.shape[0]] = dy[:h]
    return gx, gy


@lru_cache(maxsize=8)
def _poisson_denominator(h: int, w: int, lam: float) -> np.ndarray:
    """``lam`` plus the eigenvalues of the Neumann Laplacian in the DCT-II basis [shape=(h, w)] float32."""
    ey = 2.0 - 2.0 * np.cos(np.pi * np.arange(h) / h)
    ex = 2.0 - 2.0 * np.cos(np.pi * np.arange(w) / w)
    den = (lam + ey[:, None] + ex[None, :]).astype(np.float32)
    den.setflags(write=False)  # shared by every caller (cached)
    return den


def screened_poisson(values: np.ndarray, gx: np.ndarray, gy: np.ndarray, *, length: float) -> np.ndarray:
    """The image whose gradients are ``(gx, gy)`` and whose values stay near ``values``.

    Minimizes ``sum (u[x+1] - u[x] - gx)^2 + sum (u[y+1] - u[y] - gy)^2 +
    sum (u - values)^2 / length^2`` over the frame, edges free (Neumann),
    exactly, by the discrete cosine transform.  Where ``values`` already has
    the gradients it is returned unchanged; a step that the gradients lack
    is spread over about ``length`` pixels either side.

    Parameters
    ----------
    values : np.ndarray [shape=(H, W, C)] float32
        The composite.
    gx, gy : np.ndarray [shape=(H, W, C)] float32
        The wanted forward differences along x and y (the last column of
        ``gx`` and the last row of ``gy`` are not used: no pair there).
    length : float
        How far a step is spread, in pixels (> 0).

    Returns
    -------
    np.ndarray [shape=(H, W, C)] float32
    """
    from scipy.fft import dctn, idctn

    if not (np.isfinite(length) and length > 0):
        raise ParameterError(f"length: expected a finite number > 0, got {length!r}")
    h, w = values.shape[:2]
    div = gx.copy()  # the divergence, backward differences of the forward ones (none beyond the edges)
    div[:, -1] = 0.0
    div[:, 1:] -= gx[:, :-1]
    div[:-1] += gy[:-1]
    div[1:] -= gy[:-1]
    lam = 1.0 / float(length) ** 2
    den = _poisson_denominator(h, w, lam)
    out = np.empty(values.shape, np.float32)
    for ch in range(values.shape[2]):
        rhs = lam * values[..., ch] - div[..., ch]
        out[..., ch] = idctn(dctn(rhs, type=2, norm="ortho", workers=1) / den, type=2, norm="ortho", workers=1)
    return out
