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


def test_strips_are_a_quarter_wider_than_the_squares_with_a_wider_band():
    from chaosynth.texture.moments import strip_size

    assert strip_size(59, 192) == (74, 31)  # the HD flame crop: 59-px squares, 22-px overlap
    assert strip_size(39, 320) == (49, 20)  # its 320x180 downscale
    assert strip_size(96, 1280) == (120, 50)  # the full frame
    assert strip_size(59, 100) == (59, 25)  # at most half the frame's width, but never narrower than the squares
    assert strip_size(2, 50) == (2, 0)  # too small for an overlap


def test_the_renderer_widens_automatic_strips_only():
    from chaosynth.texture.coherent import CoherentParams, synthesize_coherent
    from chaosynth.texture.moments import auto_patch, strip_size

    rng = np.random.default_rng(0)
    s = np.empty((40, 96))
    s[0] = rng.standard_normal(96)
    for i in range(1, 40):
        s[i] = 0.8 * s[i - 1] + 0.6 * rng.standard_normal(96)
    y = np.arange(64)[None, :, None]
    clip = np.clip(
        127 + 60 * s[:, None, :] * (1 + 0.1 * np.sin(2 * np.pi * (y + 2 * np.arange(40)[:, None, None]) / 24)), 0, 255
    )
    clip = np.rint(clip).astype(np.uint8)[..., None]  # vertical streaks rising 2 px a frame: rendered in strips
    _, stats = synthesize_coherent(clip, 5)
    assert stats["strips"]
    assert (stats["patch"], stats["overlap"]) == strip_size(auto_patch(clip)[0], 96)
    assert stats["patch"] > auto_patch(clip)[0]
    _, stats = synthesize_coherent(clip, 5, params=CoherentParams(patch=20))  # a given width is kept
    assert stats["strips"] and stats["patch"] == 20
