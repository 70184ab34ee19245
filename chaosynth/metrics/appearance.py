"""Appearance of synthesized frames against the source's: grain, seam lines, structure, colour.

The time statistics (:mod:`~chaosynth.metrics.variability`) pass a continuation
made of blocks in wrong colours; these figures look at single frames (issue #11):

* :func:`grain` -- mean spatial gradient of the synthesis over the source's;
* :func:`seam_score` -- whether some column or row of the gradient profile stands out;
* :func:`structure_ratio` -- how close synthesized frames come to some source frame (SSIM)
  compared with how close source frames come to each other;
* :func:`off_palette` -- share of pixels in CIELAB chroma bins the source never uses;
* :func:`~chaosynth.metrics.edges.straight_edges` -- straight, axis-aligned edges in single
  frames (the sides of rectangular pieces) against the source's;

gathered by :func:`appearance_report`.  Acceptance bands (issue #11): grain
0.9-1.1 (whole continuation and each of the first 5 frames), seam score <= 1.2,
structure ratio >= 0.9, off-palette share <= 0.005.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.jsonsafe import jsonable
from chaosynth.metrics._common import _chunk, _diffable, _luma, _ratio, _same_frame_shape, _video
from chaosynth.metrics.copies import _coarse, _sq_distances
from chaosynth.metrics.edges import straight_edges
from chaosynth.pixels import to_uint8
from chaosynth.validation import positive_int

__all__ = ["appearance_report", "grain", "off_palette", "seam_score", "structure_ratio"]

N_FIRST = 5  # frames after the junction reported one by one
CHROMA_BIN = 4.0  # CIELAB a*, b* units per histogram bin
_BIN_OFFSET = 64  # sRGB's a*, b* lie within -128..127, i.e. bins -32..31
MIN_GAP = 3  # a source frame's reference neighbours are at least this many frames away (|dt| > 2)


def _pair(source, synth) -> tuple[np.ndarray, np.ndarray]:
    s = _video(source, "source")
    y = _video(synth, "synth")
    _same_frame_shape(s, y, "source", "synth")
    if s.shape[1] < 2 or s.shape[2] < 2:
        raise ParameterError(f"source: frames must be at least 2x2 pixels, got shape {s.shape[1:]}")
    return s, y


def _gradient_profiles(v: np.ndarray) -> dict:
    """One chunked pass of forward differences (exact on integer data).

    Returns ``frame`` [shape=(T,)]: mean |dx| + mean |dy| of each frame (over
    pixels and channels); ``cols`` [shape=(W-1,)]: mean |dx| across the line
    between columns c-1 and c (index c-1), over frames, rows and channels;
    ``rows`` [shape=(H-1,)]: the same for |dy| across row lines.
    """
    t, h, w, c = v.shape
    step = _chunk(v)
    frame = np.empty(t)
    cols = np.zeros(w - 1)
    rows = np.zeros(h - 1)
    for i in range(0, t, step):
        x = _diffable(v, i, i + step)
        gx = np.abs(np.diff(x, axis=2)).astype(np.float64, copy=False)  # (n, H, W-1, C)
        gy = np.abs(np.diff(x, axis=1)).astype(np.float64, copy=False)  # (n, H-1, W, C)
        n = x.shape[0]
        frame[i : i + n] = gx.reshape(n, -1).mean(axis=1) + gy.reshape(n, -1).mean(axis=1)
        cols += gx.sum(axis=(0, 1, 3))
        rows += gy.sum(axis=(0, 2, 3))
    return {"frame": frame, "cols": cols / (t * h * c), "rows": rows / (t * w * c)}


def _grain(ps: dict, py: dict) -> dict:
    ref = float(ps["frame"].mean())
    return {
        "grain": _ratio(float(py["frame"].mean()), ref),
        "grain_first": [_ratio(float(g), ref) for g in py["frame"][:N_FIRST]],
        "gradient_source": ref,
        "gradient_synth": float(py["frame"].mean()),
    }


def grain(source: ArrayLike, synth: ArrayLike) -> dict:
    """Mean spatial gradient of the synthesized frames over the source's.

    The gradient of a frame is ``mean |dx| + mean |dy|`` (forward differences
    along columns and rows, averaged over pixels and colour channels).

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
        The input clip, 0-255 scale.
    synth : np.ndarray [shape=(T2, H, W[, C])]
        The synthesized continuation only (not the copy of the source).

    Returns
    -------
    dict
        ``grain``: mean gradient over all synthesized frames / mean over source
        frames (1.0 = as sharp as the source; > 1 grainy or blocky, < 1 blurred);
        ``grain_first``: the same for each of the first 5 synthesized frames on
        its own (the junction); ``gradient_source``, ``gradient_synth``: the two
        means in grey levels per pixel.  A flat source gives 1.0 against a flat
        synthesis and inf otherwise.
    """
    s, y = _pair(source, synth)
    return _grain(_gradient_profiles(s), _gradient_profiles(y))


def _profile_score(syn: np.ndarray, src: np.ndarray, floor: float = 0.0) -> tuple[float, int]:
    e = floor * float(np.median(src))
    r = np.array([_ratio(float(a) + e, float(b) + e) for a, b in zip(syn, src)])
    med = float(np.median(r))
    worst = int(np.argmax(r))
    return _ratio(float(r[worst]), med), worst + 1


def _seams(ps: dict, py: dict, floor: float = 0.0) -> dict:
    sx, cx = _profile_score(py["cols"], ps["cols"], floor)
    sy, cy = _profile_score(py["rows"], ps["rows"], floor)
    return {
        "seam_score": max(sx, sy),
        "seam_score_columns": sx,
        "seam_score_rows": sy,
        "seam_worst_column": cx,
        "seam_worst_row": cy,
    }


def seam_score(source: ArrayLike, synth: ArrayLike, *, floor: float = 0.0) -> dict:
    """How much the worst column or row line of the gradient profile stands out.

    For each column line c (between pixel columns c-1 and c), ``r(c)`` is the
    mean over synthesized frames, rows and channels of ``|dx|`` across it,
    divided by the same mean for the source (so edges the source has in place
    cancel out, and so does an overall change of sharpness).  The column score
    is ``max r / median r``; the row score likewise with ``|dy|``.  No patch
    grid is assumed: any line that stands out counts.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
    synth : np.ndarray [shape=(T2, H, W[, C])]
        The synthesized continuation; same H, W and C.
    floor : float
        0 (default) is the definition above.  A value f > 0 adds f times the
        median source profile to both terms of every ratio,
        ``r(c) = (syn(c) + e) / (src(c) + e)``, so lines where the source is
        nearly flat (a black background, a plain wall) no longer turn noise
        into a large ratio; 0.1 is a reasonable choice.

    Returns
    -------
    dict
        ``seam_score``: the worse of the two (1.0 = no line stands out; the
        acceptance bound is 1.2), ``seam_score_columns``, ``seam_score_rows``,
        and ``seam_worst_column`` / ``seam_worst_row``: the line x (between
        pixels x-1 and x) where each maximum is.
    """
    s, y = _pair(source, synth)
    f = float(floor)
    if not (math.isfinite(f) and f >= 0):
        raise ParameterError(f"floor: must be a finite number >= 0, got {floor!r}")
    return _seams(_gradient_profiles(s), _gradient_profiles(y), f)


def _spread(n: int, k: int | None) -> np.ndarray:
    """At most k evenly spread indices of range(n) (all if k is None), deterministic."""
    if k is None or n <= k:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, k).round().astype(np.int64))


def _best_ssim(queries: np.ndarray, refs: np.ndarray, bound: np.ndarray, candidates: int | None) -> np.ndarray:
    """For each query frame, the highest SSIM over its ``candidates`` nearest refs by ``bound``.

    ``bound[q, j]`` ranks reference j for query q (inf = excluded); None = every
    allowed reference.
    """
    from skimage.metrics import structural_similarity

    out = np.full(queries.shape[0], -math.inf)
    for q in range(queries.shape[0]):
        allowed = np.flatnonzero(np.isfinite(bound[q]))
        if candidates is not None and allowed.size > candidates:
            order = np.argsort(bound[q, allowed], kind="stable")[:candidates]
            allowed = allowed[order]
        for j in allowed:
            out[q] = max(out[q], structural_similarity(queries[q], refs[j], data_range=255.0))
    return out


def _structure(s: np.ndarray, y: np.ndarray, candidates: int | None, max_queries: int | None, max_dims: int) -> dict:
    if min(s.shape[1], s.shape[2]) < 7:
        raise ParameterError(f"structure_ratio: frames must be at least 7x7 pixels, got shape {s.shape[1:]}")
    if s.shape[0] < MIN_GAP + 1:
        raise ParameterError(
            f"source: structure_ratio needs at least {MIN_GAP + 1} frames (a neighbour with |dt| > 2), got {s.shape[0]}"
        )
    gs, gy = _luma(s), _luma(y)
    qs = _spread(gs.shape[0], max_queries)
    qy = _spread(gy.shape[0], max_queries)
    cs, _ = _coarse(gs[..., None], max_dims)
    cy, _ = _coarse(gy[qy][..., None], max_dims)
    d_syn = _sq_distances(cs, cy)  # (len(qy), T)
    d_src = _sq_distances(cs, cs[qs])  # (len(qs), T)
    t = np.arange(gs.shape[0])
    d_src[np.abs(qs[:, None] - t[None, :]) < MIN_GAP] = np.inf
    syn = _best_ssim(gy[qy], gs, d_syn, candidates)
    src = _best_ssim(gs[qs], gs, d_src, candidates)
    ms, mr = float(np.median(syn)), float(np.median(src))
    return {"structure_ratio": _ratio(ms, mr), "structure_synth": ms, "structure_source": mr}


def structure_ratio(
    source: ArrayLike,
    synth: ArrayLike,
    *,
    candidates: int | None = 4,
    max_queries: int | None = 100,
    max_dims: int = 4096,
) -> dict:
    """SSIM of synthesized frames to their most similar source frame, relative to the source's own.

    ``structure_synth`` is the median over synthesized frames of the SSIM to the
    most similar source frame; ``structure_source`` the median over source
    frames of the SSIM to the most similar *other* source frame at least 3
    frames away (|dt| > 2, so the next frame does not count).  SSIM is
    scikit-image's (7x7 window, ``data_range=255``) on grey frames (the channel
    itself, or BT.601 luma ``0.299 R + 0.587 G + 0.114 B``).

    Approximation (for speed; ``candidates=None, max_queries=None`` is exhaustive):
    the most similar frame is searched only among the ``candidates`` frames
    nearest by MSE on frames block-averaged down to at most ``max_dims`` values,
    so each best SSIM is a lower bound of the exhaustive one (equal whenever the
    SSIM-best frame is among the MSE-nearest); and the medians are taken over at
    most ``max_queries`` evenly spread frames of each clip (the reference
    frames are always all source frames).  Defaults cost 4 x 200 SSIMs: about
    2.5 s for 192x192 frames, 3.5 s for 320x180.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
        At least 4 frames of at least 7x7 pixels; C in 1, 3, 4.
    synth : np.ndarray [shape=(T2, H, W[, C])]
        The synthesized continuation.
    candidates : int or None
        Exact SSIMs per frame (None: every allowed source frame).
    max_queries : int or None
        Frames of each clip whose best SSIM enters the median (None: all).
    max_dims : int
        Size of the block-averaged frames used to choose candidates.

    Returns
    -------
    dict
        ``structure_ratio`` = ``structure_synth / structure_source`` (>= 0.9
        wanted; a replay of source frames gives >= 1 since each frame finds
        itself), ``structure_synth``, ``structure_source``.
    """
    s, y = _pair(source, synth)
    k = None if candidates is None else positive_int(candidates, "candidates")
    mq = None if max_queries is None else positive_int(max_queries, "max_queries")
    return _structure(s, y, k, mq, positive_int(max_dims, "max_dims"))


def _colour_counts(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct RGB colours (rounded, clipped to 0..255) [shape=(N, 3)] and their pixel counts."""
    step = _chunk(v)
    uniq, counts = [], []
    for i in range(0, v.shape[0], step):
        x = v[i : i + step, ..., :3]
        if x.dtype != np.uint8:
            x = to_uint8(x)
        packed = (x[..., 0].astype(np.uint32) << 16) | (x[..., 1].astype(np.uint32) << 8) | x[..., 2]
        u, c = np.unique(packed, return_counts=True)
        uniq.append(u)
        counts.append(c)
    u_all = np.concatenate(uniq)
    c_all = np.concatenate(counts)
    u, inv = np.unique(u_all, return_inverse=True)
    n = np.bincount(inv, weights=c_all, minlength=u.size)
    rgb = np.stack([(u >> 16) & 255, (u >> 8) & 255, u & 255], axis=1).astype(np.uint8)
    return rgb, n


# sRGB (D65) to CIE XYZ and the D65 2-degree white: the constants of skimage.color.rgb2lab
_XYZ_FROM_RGB = np.array(
    [[0.412453, 0.357580, 0.180423], [0.212671, 0.715160, 0.072169], [0.019334, 0.119193, 0.950227]]
)
_D65_WHITE = np.array([0.95047, 1.0, 1.08883])


def rgb_to_lab(rgb: np.ndarray) -> np.ndarray:
    """CIELAB (D65, 2-degree observer) of RGB values in 0..1 [shape=(..., 3)] float64.

    The same operations, in the same order, as ``skimage.color.rgb2lab``:
    on every 8-bit colour as an (N, 1, 3) array the results are equal bit for
    bit (a 2-D array goes through another matrix product, and differs by up
    to 3e-13; tests check both).  Importing
    ``skimage.color`` imports ``scipy.linalg``, 0.35 s of the renderer's
    3-second goal on a 64x64 colour clip, spent only to decide whether the
    clip is a flame (:func:`chaosynth.texture.moments.blend_off_palette`).
    """
    arr = np.array(rgb, dtype=np.float64)
    mask = arr > 0.04045
    arr[mask] = np.power((arr[mask] + 0.055) / 1.055, 2.4)
    arr[~mask] /= 12.92
    arr = (arr @ _XYZ_FROM_RGB.T) / _D65_WHITE
    mask = arr > 0.008856
    arr[mask] = np.cbrt(arr[mask])
    arr[~mask] = 7.787 * arr[~mask] + 16.0 / 116.0
    x, y, z = arr[..., 0], arr[..., 1], arr[..., 2]
    return np.stack([(116.0 * y) - 16.0, 500.0 * (x - y), 200.0 * (y - z)], axis=-1)


def _chroma_bins(rgb: np.ndarray) -> np.ndarray:
    """(a*, b*) bin index pairs [shape=(N, 2)] of uint8 RGB colours (:func:`rgb_to_lab`)."""
    lab = rgb_to_lab(rgb.reshape(-1, 1, 3).astype(np.float64) / 255.0).reshape(-1, 3)
    return np.floor(lab[:, 1:] / CHROMA_BIN).astype(np.int64)


def _off_palette(s: np.ndarray, y: np.ndarray) -> float:
    if s.shape[3] == 1:
        return 0.0
    if s.shape[3] not in (3, 4):
        raise ParameterError(f"off_palette: expected 1 (grey), 3 (RGB) or 4 (RGBA) channels, got {s.shape[3]}")
    src_rgb, _ = _colour_counts(s)
    syn_rgb, syn_n = _colour_counts(y)
    bs, by = _chroma_bins(src_rgb) + _BIN_OFFSET, _chroma_bins(syn_rgb) + _BIN_OFFSET
    used = np.zeros((2 * _BIN_OFFSET, 2 * _BIN_OFFSET), dtype=bool)
    used[bs[:, 0], bs[:, 1]] = True
    off = ~used[by[:, 0], by[:, 1]]
    return float(syn_n[off].sum() / syn_n.sum())


def off_palette(source: ArrayLike, synth: ArrayLike) -> float:
    """Share of synthesized pixels whose CIELAB chroma the source never shows.

    Pixels are rounded and clipped to 0..255 (as written to a video) and
    converted to CIELAB (D65, as ``skimage.color.rgb2lab``: :func:`rgb_to_lab`); the (a*, b*) plane is cut
    into 4x4-unit bins, and a synthesized pixel is off-palette when its bin
    holds no source pixel (lightness is ignored: a darker or brighter shade of a
    source colour is not off-palette).

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
        C = 1 (grey: the result is 0.0), 3 (RGB) or 4 (RGBA, alpha ignored).
    synth : np.ndarray [shape=(T2, H, W[, C])]

    Returns
    -------
    float
        In [0, 1]; the acceptance bound is 0.005.
    """
    s, y = _pair(source, synth)
    return _off_palette(s, y)


def appearance_report(
    source: ArrayLike,
    synth: ArrayLike,
    *,
    candidates: int | None = 4,
    max_queries: int | None = 100,
    max_dims: int = 4096,
) -> dict:
    """Every appearance figure of a synthesized continuation, JSON-ready.

    Parameters
    ----------
    source : np.ndarray [shape=(T, H, W[, C])]
        The input clip (at least 4 frames of at least 7x7 pixels).
    synth : np.ndarray [shape=(T2, H, W[, C])]
        The synthesized continuation only.
    candidates, max_queries, max_dims
        See :func:`structure_ratio`.

    Returns
    -------
    dict
        Plain floats/ints/lists (non-finite values as None): the keys of
        :func:`grain` (``grain``, ``grain_first``, ``gradient_source``,
        ``gradient_synth``), of :func:`seam_score` (``seam_score``,
        ``seam_score_columns``, ``seam_score_rows``, ``seam_worst_column``,
        ``seam_worst_row``), of :func:`structure_ratio` (``structure_ratio``,
        ``structure_synth``, ``structure_source``), ``off_palette`` and the keys
        of :func:`chaosynth.metrics.edges.straight_edges` (``straight_edges``,
        ``straight_edges_rows``, ``straight_edges_columns``, ...).
    """
    s, y = _pair(source, synth)
    k = None if candidates is None else positive_int(candidates, "candidates")
    mq = None if max_queries is None else positive_int(max_queries, "max_queries")
    md = positive_int(max_dims, "max_dims")
    ps, py = _gradient_profiles(s), _gradient_profiles(y)
    report = {
        **_grain(ps, py),
        **_seams(ps, py),
        **_structure(s, y, k, mq, md),
        "off_palette": _off_palette(s, y),
        **straight_edges(s, y),
    }
    return jsonable(report)
