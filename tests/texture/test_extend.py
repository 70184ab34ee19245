"""chaosynth.texture.extend: one clip of ``chaosynth batch`` (length by factor, the short-clip error)."""

import numpy as np
import pytest

from chaosynth.errors import InputError
from chaosynth.params import PredictParams
from chaosynth.presets import TEXTURE_MIN_FRAMES
from chaosynth.texture.extend import extend_clip, frames_for_factor
from chaosynth.texture.pipeline import synthesize_texture


@pytest.mark.parametrize("t, factor, total", [(68, 1.5, 102), (10, 1.01, 10), (40, 3.0, 120), (7, 1.5, 10)])
def test_frames_for_factor(t, factor, total):
    assert frames_for_factor(t, factor) == total


def test_extend_clip_is_synthesize_texture_from_the_last_frame():
    t = np.arange(20)[:, None, None, None]
    x = np.arange(24)[None, None, :, None]
    clip = (127 + 100 * np.sin(2 * np.pi * (x - t) / 12)).astype(np.uint8).repeat(24, axis=1)
    params = PredictParams(neighbours=4)
    new, summary = extend_clip(clip, 1.5, params=params, patch=12, overlap=4)
    ref, stats = synthesize_texture(clip, 10, params=params, patch=12, overlap=4, start=19)
    np.testing.assert_array_equal(new, ref)
    stats.pop("border_lines", None)
    timings = [k for k in stats if "seconds" in k]
    assert timings and set(timings) <= set(summary)
    head = {"input_frames": 20, "output_frames": 30, "synthesized_frames": 10, "size": [24, 24, 1]}
    assert {k: v for k, v in summary.items() if k not in timings} == {
        **head,
        **{k: v for k, v in stats.items() if k not in timings},
    }
    assert "border_lines" not in summary


def test_a_short_clip_is_an_input_error_naming_it():
    clip = np.zeros((TEXTURE_MIN_FRAMES - 1, 8, 8, 1), np.uint8)
    with pytest.raises(InputError, match=rf"^walk.avi: {TEXTURE_MIN_FRAMES - 1} frames are too short"):
        extend_clip(clip, 2.0, name="walk.avi")
