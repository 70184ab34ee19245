"""The source clip as a set of moments: per-patch distances, the clip's lag/dimension, patch size.

The coherent renderer (:mod:`chaosynth.texture.coherent`) never averages
pixels of different moments: each output patch shows one source moment.  What
it needs from the source is computed here once:

* :func:`patch_distance_tables` — for every patch, the mean squared distance
  between every two source moments, on frames block-averaged by ``factor``
  (the patch's state; a 4x average keeps the shape of a flame tongue and drops
  the grain that no two moments share);
* :func:`clip_lag_dim` — the delay and dimension of the clip's leading
  whole-frame principal components (mutual information and false nearest
  neighbours, :func:`chaosynth.embedding.estimate.estimate_embedding`), which
  set how much of a patch's history a transition must match;
* :func:`correlation_length` / :func:`auto_patch` — the patch size from the
  content: a patch should hold a few spatial correlation lengths of the
  motion and at least a fifth to a fourth of the frame
  (:func:`frame_fraction`), so that one moment's patch is a
  recognisable piece of the texture (correlation lengths measured: 54x29 px
  on the HD flame crop, 7x5 px on fire5, 6x23 px on the flag crop);
* :func:`blend_off_palette` — whether two moments may be cross-faded without
  leaving the clip's palette.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from chaosynth.errors import ParameterError
from chaosynth.neighbours import pairwise_sq_dists

__all__ = [
    "auto_patch",
    "blend_off_palette",
    "block_mean",
    "clip_lag_dim",
    "correlation_length",
    "default_overlap",
    "patch_distance_tables",
    "strip_size",
]

#: Smallest and largest automatic patch size (pixels).
PATCH_RANGE = (24, 96)
#: a clip whose mean |dx| is at least this many times its mean |dy| gets patches of the frame's full
#: height (:func:`vertical_grain`, :func:`use_strips`): HD flame crop 2.00, flame 320x180 1.86, the
#: whole HD flame in grey 1.82; the other shared clips 1.43 (fire5) and below
STRIP_ANISOTROPY = 1.6
#: ... unless a sideways shift explains its frame-to-frame change this much better than an up-down one
#: (:func:`sideways_motion`; a grating moving across: 0.0; the flames 1.01-1.03)
STRIP_SIDEWAYS = 0.9
#: strips are this many times the square patch :func:`auto_patch` gives, and overlap by this share of their
#: width (:func:`strip_size`)
STRIP_WIDEN = 1.25
STRIP_OVERLAP = 5 / 12


def block_mean(frames: np.ndarray, factor: int) -> np.ndarray:
    """Frames averaged over ``factor x factor`` blocks (edges replicated to whole blocks).

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)]
    factor : int

    Returns
    -------
    np.ndarray [shape=(T, ceil(H/factor), ceil(W/factor), C)] float32
    """
    if factor < 1:
        raise ParameterError(f"factor: must be >= 1, got {factor}")
    t, h, w, c = frames.shape
    hc, wc = -(-h // factor), -(-w // factor)
    out = np.empty((t, hc, wc, c), np.float32)
    step = max(1, 8_000_000 // max(1, hc * factor * wc * factor * c))  # ~32 MB of float32 at a time
    for a in range(0, t, step):
        b = min(t, a + step)
        pad = np.empty((b - a, hc * factor, wc * factor, c), np.float32)
        pad[:, :h, :w] = frames[a:b]
        pad[:, h:, :w] = pad[:, h - 1 : h, :w]
        pad[:, :, w:] = pad[:, :, w - 1 : w]
        out[a:b] = pad.reshape(b - a, hc, factor, wc, factor, c).mean(axis=(2, 4))
    return out


def patch_distance_tables(
    frames: np.ndarray, boxes: Sequence[tuple[int, int, int, int]], factor: int = 4
) -> np.ndarray:
    """For every patch, the distance between every two source moments.

    Parameters
    ----------
    frames : np.ndarray [shape=(T, H, W, C)]
    boxes : sequence of (y0, y1, x0, x1)
    factor : int
        Block size of the averaged frames the distances are measured on.

    Returns
    -------
    np.ndarray [shape=(len(boxes), T, T)] float32
        Mean squared difference of the patch's block means between moments
        s and s' (symmetric, zero diagonal).
    """
    cv = block_mean(frames, factor)
    t = frames.shape[0]
    out = np.empty((len(boxes), t, t), np.float32)
    for i, (y0, y1, x0, x1) in enumerate(boxes):
        blk = cv[
            :,
            y0 // factor : max(y0 // factor + 1, -(-y1 // factor)),
            x0 // factor : max(x0 // factor + 1, -(-x1 // factor)),
        ]
        z = blk.reshape(t, -1)
        out[i] = pairwise_sq_dists(z) / max(1, z.shape[1])  # mean over the state's values
    return out


def clip_lag_dim(frames: np.ndarray, *, components: int = 5, max_dim: int = 6) -> tuple[int, int]:
    """Delay and dimension of the clip's leading whole-frame principal components.

    The medians over the ``components`` leading components of the lag chosen
    by mutual information and the dimension chosen by false nearest
    neighbours.  A clip that does not move gives ``(1, 1)``.
    """
    from chaosynth.embedding.estimate import estimate_embedding

    cv = block_mean(frames, 4)
    x = cv.reshape(cv.shape[0], -1).astype(np.float64)
    x -= x.mean(axis=0)
    # principal components from the T x T Gram matrix (T is far smaller than the pixel count)
    ev, vec = np.linalg.eigh(x @ x.T)
    ev, vec = ev[::-1], vec[:, ::-1]
    if ev.size == 0 or ev[0] <= 1e-12:
        return 1, 1
    k = int(min(components, (ev > 1e-12 * ev[0]).sum()))
    est = estimate_embedding(vec[:, :k] * np.sqrt(np.maximum(ev[:k], 0)), max_dim=max_dim)
    moving = ~est.constant
    if not moving.any():
        return 1, 1
    return int(np.median(est.lags[moving])), int(max(1, np.median(est.dims[moving])))


def correlation_length(frames: np.ndarray, *, threshold: float = 0.5) -> tuple[int, int]:
    """Spatial correlation length of the motion, in pixels, down the rows and across the columns.

    The smallest shift at which the autocorrelation of the frames' temporal
    fluctuation (each pixel less its mean over time, each frame less its
    mean, in luma) falls below ``threshold``; half the frame size when it
    never does.  Autocorrelations of every shift at once by FFT, on at most
    24 frames, halved in size until a frame holds at most 256 x 256 pixels
    (lengths are given in the input's pixels).
    """
    v, scale = _grey_small(frames, 24)
    v = v - v.mean(axis=0)
    v = v - v.mean(axis=(1, 2), keepdims=True)  # flicker of the whole frame is no spatial scale
    out = []
    for axis in (1, 2):
        n = v.shape[axis]
        spec = np.fft.rfft(v, n=2 * n, axis=axis)
        ac = np.fft.irfft(np.abs(spec) ** 2, n=2 * n, axis=axis)
        ac = ac.sum(axis=tuple(a for a in (0, 1, 2) if a != axis))[:n] / (n - np.arange(n))
        length = max(1, n // 2)
        if ac[0] > 0:
            below = np.nonzero(ac[1 : n // 2] / ac[0] < threshold)[0]
            if below.size:
                length = int(below[0]) + 1
        out.append(length * scale)
    return out[0], out[1]


def _grey_small(frames: np.ndarray, count: int) -> tuple[np.ndarray, int]:
    """At most ``count`` evenly spread frames, grey float32, halved in size until at most 256 x 256.

    Returns the frames [shape=(n, H // scale, W // scale)] and ``scale``.
    """
    v = frames[:: max(1, -(-frames.shape[0] // count))]
    scale = 1
    while v.shape[1] * v.shape[2] > 256 * 256 * (scale * scale):
        scale *= 2
    v = block_mean(v, scale) if scale > 1 else v.astype(np.float32)
    return (v.mean(axis=-1) if v.shape[-1] > 1 else v[..., 0]), scale


def sideways_motion(frames: np.ndarray, *, shift: int = 3, pairs: int = 24) -> float:
    """How much better a sideways shift explains the frame-to-frame change than an up-down one.

    For evenly spread pairs of consecutive frames (grey, at most 256 x 256):
    the least mean squared difference of the second frame from the first
    shifted by 1 to ``shift`` pixels across, over the same for shifts up or
    down; below 1 the texture moves sideways (a grating moving across: 0.0),
    about 1 where neither explains it (flames, whose tongues change faster
    than they move: 1.01-1.03).
    """
    t = frames.shape[0]
    idx = np.unique(np.linspace(0, t - 2, min(pairs, t - 1)).round().astype(np.int64))
    a, b = _grey_small(frames[idx], idx.size)[0], _grey_small(frames[idx + 1], idx.size)[0]
    h, w = a.shape[1:]
    m = int(min(shift, (h - 1) // 2, (w - 1) // 2))
    if m < 1:
        return 1.0
    core = b[:, m : h - m, m : w - m]

    def err(dy: int, dx: int) -> float:
        return float(((a[:, m + dy : h - m + dy, m + dx : w - m + dx] - core) ** 2).mean())

    across = min(err(0, s) for s in range(-m, m + 1) if s)
    updown = min(err(s, 0) for s in range(-m, m + 1) if s)
    if updown == 0:
        return 1.0 if across == 0 else np.inf
    return across / updown


def vertical_grain(frames: np.ndarray) -> float:
    """Mean |dx| over mean |dy| of the frames (at most 25 evenly spread, grey, at most 256 x 256).

    Above 1 the texture's structures run up and down more than across
    (flames rise in tongues): a horizontal join cuts across them, a vertical
    one can run along them.
    """
    v = _grey_small(frames, 25)[0]
    dx = float(np.abs(np.diff(v, axis=2)).mean()) if v.shape[2] > 1 else 0.0
    dy = float(np.abs(np.diff(v, axis=1)).mean()) if v.shape[1] > 1 else 0.0
    return dx / dy if dy > 0 else (np.inf if dx > 0 else 1.0)


def use_strips(frames: np.ndarray) -> bool:
    """Patches of the frame's full height: structures that run up and down, not moving sideways.

    :func:`vertical_grain` at least :data:`STRIP_ANISOTROPY` and
    :func:`sideways_motion` at least :data:`STRIP_SIDEWAYS`.  On the HD flame
    crop at 3x (seeds 0-2) the straight horizontal edges of the joins
    (:func:`chaosynth.metrics.straight_edges`) went from 1.44-1.48 to
    1.18-1.19 of the source's, and on the flame 320x180 the seam score from
    1.56-1.70 to 1.14-1.20 (BENCHMARKS.md, "Strips of the frame's height on
    flames").  A grating that moves across its own lines keeps square
    patches: in strips a third of the frame wide, a change of moment showed
    as a wrong phase in 4 of 40 frames (none with squares).
    """
    if frames.shape[1] < 2 or frames.shape[2] < 2 or frames.shape[0] < 2:
        return False
    return vertical_grain(frames) >= STRIP_ANISOTROPY and sideways_motion(frames) >= STRIP_SIDEWAYS


def default_overlap(patch: int, *, share: float = 0.375) -> int:
    """The coherent renderer's overlap for a patch size: ``share`` of it, 3/8 unless given (at least 1; 0 under 3 px)."""
    return max(1, int(round(share * patch))) if patch > 2 else 0


def frame_fraction(side: int) -> float:
    """Least patch size as a fraction of the frame's shorter side: 1/5 up to 128 px, 1/4 from 288 px.

    Linear in between.  Measured at 2x, seed 0 (BENCHMARKS.md, "Patch size
    on full frames"): on the full DynTex flag (352x288) 58-px patches
    (a fifth) left its flying end ghosted in most frames, the double
    exposures of patches fading between moments where the end lies at
    different places; 72 px (a fourth) keep it sharp in most frames (96 px in
    all, but the full boiling water then becomes a replay: 62% of its frames
    near-copies, 16% at 72 px).  On the 128x128 crops a fourth is worse over
    seeds 0-2: boiling-water drift 0.24-0.30 -> 0.30-0.39 (fewer patches, so
    fewer independent moments in a frame), flag-crop seam 1.13-1.19 ->
    1.17-1.23.
    """
    return 0.2 + 0.05 * float(np.clip((side - 128) / 160.0, 0.0, 1.0))


def auto_patch(frames: np.ndarray) -> tuple[int, int]:
    """Patch size and overlap from the content.

    ``patch = max(1.5 x`` the geometric mean of the two correlation lengths,
    :func:`frame_fraction` of the frame's shorter side``)``, within
    :data:`PATCH_RANGE`; overlap :func:`default_overlap`.  The correlation
    length alone sees only the ripples of a whole object: on the full DynTex
    flag (352x288) it gives 24 px, and patches that small shred the flag's
    flying end into moments that do not fit together (seam score 3.9; 2.3 at
    58 px, a fifth of the frame; sharp at 72 px, a fourth).
    """
    ly, lx = correlation_length(frames)
    h, w = frames.shape[1], frames.shape[2]
    side = min(h, w)
    size = int(round(max(1.5 * np.sqrt(ly * lx), frame_fraction(side) * side)))
    size = int(np.clip(size, *PATCH_RANGE))
    size = max(2, min(size, max(h, w)))
    return size, default_overlap(size)


def strip_size(patch: int, width: int) -> tuple[int, int]:
    """Width and overlap of the strips that replace square patches of ``patch`` px on a frame ``width`` wide.

    ``STRIP_WIDEN`` times the patch (at most half the frame's width, at
    least the patch), overlapping by ``STRIP_OVERLAP`` of it.  With the
    joins in the gradient domain, fewer and wider joins give the cuts room
    to follow the flames' own edges and spread each step further.  Measured
    at 3x (BENCHMARKS.md, "Wider strips"): the flame crop's seam score over
    seeds 0-7 went 1.13-1.24 (mean 1.18; 59-px strips overlapping by 22) ->
    1.12-1.16 (mean 1.14; 74 px by 31), the flame 320x180's over seeds 0-3
    1.13-1.15 -> 1.10-1.13 (39 by 15 -> 49 by 20), near-copies 0-3%.
    Wider still (96 by 48 on the crop) scored 1.20-1.31; the wider band alone
    (59 by 30) 1.13-1.17.
    """
    strip = int(round(STRIP_WIDEN * patch))
    strip = max(int(patch), min(strip, width // 2))
    return strip, default_overlap(strip, share=STRIP_OVERLAP)


#: Pixels per frame (about 160 x 90) on which :func:`blend_off_palette` judges a clip's palette.
PALETTE_SAMPLE = 14_400


def blend_off_palette(frames: np.ndarray, *, pairs: int = 12) -> float:
    """Share of pixels off the clip's palette when two of its moments are averaged.

    Evenly spread pairs of frames half a clip apart are blended 50/50 and
    scored by :func:`chaosynth.metrics.off_palette` against the clip, on
    about :data:`PALETTE_SAMPLE` pixels of each frame (every other pixel or
    sparser).  Grey clips give 0.  Measured: HD flame crop 8.2% (white-yellow
    over dark red makes pink-grey a flame never shows), its 320x180 downscale
    1.8%, the full 1280x720 frame 0.5%, fire5 0.03%, tree, ocean, flag 0.00%.

    The sample is fixed because the palette is the set of chroma bins some
    source pixel falls in: every other pixel of the full HD frame (27 million
    source pixels) reaches nearly every bin a blend can make, and the
    full-frame flame scored 0.0, was rendered with fades and a forecast
    junction, and showed its last source frame as a ghost over the first
    five new frames.
    """
    if frames.shape[-1] != 3 or frames.shape[0] < 2:
        return 0.0
    from chaosynth.metrics import off_palette

    t, h, w = frames.shape[:3]
    a = np.linspace(0, t - 1, min(pairs, t), dtype=np.int64)
    b = (a + t // 2) % t
    step = max(2, int(round(np.sqrt(h * w / PALETTE_SAMPLE))))
    sub = frames[:, ::step, ::step]
    mix = ((sub[a].astype(np.float32) + sub[b]) / 2.0).round().astype(np.uint8)
    return float(off_palette(sub, mix))
