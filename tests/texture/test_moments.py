"""Tests of chaosynth.texture.moments: the clip measurements the coherent renderer's automatic settings use."""

import numpy as np

from chaosynth.texture.moments import blend_off_palette


def _flame_like(h, w, *, t=12, seed=0):
    """A yellow-white flame over dark red whose edge moves, with noise and rare sparks of any colour."""
    rng = np.random.default_rng(seed)
    x = np.arange(w)[None, :]
    frames = np.empty((t, h, w, 3), np.float32)
    for k in range(t):
        inside = (x < w * (0.3 + 0.4 * k / t))[..., None]
        frames[k] = np.where(inside, [250.0, 235.0, 170.0], [130.0, 25.0, 10.0])
    frames += rng.normal(0, 4, frames.shape)
    sparks = rng.random(frames.shape[:3]) < 1 / 500
    frames[sparks] = rng.integers(0, 256, (int(sparks.sum()), 3))
    return np.clip(frames, 0, 255).round().astype(np.uint8)


def test_blend_off_palette_does_not_depend_on_the_frame_size():
    # the same content at 160x90 and 1280x720: blending two moments makes the same pink-orange in the band
    # between the two edges (a fifth of the frame), which neither moment shows; the rare sparks reach more
    # chroma bins the more pixels there are, and on every other pixel of the large frame they had covered
    # most of the blend's bins (0.036 against 0.20)
    small = blend_off_palette(_flame_like(90, 160))
    large = blend_off_palette(_flame_like(720, 1280))
    assert 0.15 < small < 0.25
    assert abs(large - small) < 0.2 * small


def test_blend_off_palette_grey():
    grey = np.random.default_rng(1).integers(0, 256, (6, 20, 20, 1), dtype=np.uint8)
    assert blend_off_palette(grey) == 0.0
