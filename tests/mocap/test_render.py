"""Stick-figure rendering: shape, dtype, content, colours, determinism, camera follow."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.mocap.render import BACKGROUND, BLUE, GREEN, RED, iter_stick_figure, render_stick_figure


def _has_colour(img, colour, margin=60):
    """Some pixel whose dominant channel is the dominant channel of ``colour``, by ``margin``."""
    k = int(np.argmax(colour))
    px = img.astype(int)
    others = np.delete(px, k, axis=-1).max(axis=-1)
    return bool(np.any(px[..., k] - others > margin))


@pytest.fixture(scope="module")
def frames(skel07, walk07):
    return render_stick_figure(skel07, walk07.values[:40], size=(160, 120), trail=20)


def test_shape_dtype_not_blank(frames):
    assert frames.shape == (40, 120, 160, 3) and frames.dtype == np.uint8
    for img in frames[[0, -1]]:
        dark = np.all(img < 80, axis=-1)
        assert 100 < dark.sum() < 0.2 * dark.size  # a figure, not a blot
        assert np.any(np.any(img != BACKGROUND, axis=-1) & ~dark)  # grid and trails


def test_trail_colours(frames, skel07, walk07):
    last = frames[-1]
    assert _has_colour(last, RED) and _has_colour(last, BLUE) and _has_colour(last, GREEN)
    none = render_stick_figure(skel07, walk07.values[:40:13], size=(160, 120), trail=0)
    assert not any(_has_colour(none[-1], c) for c in (RED, BLUE, GREEN))


def test_deterministic(frames, skel07, walk07):
    again = render_stick_figure(skel07, walk07.values[:40], size=(160, 120), trail=20)
    assert np.array_equal(frames, again)
    streamed = np.stack(list(iter_stick_figure(skel07, walk07.values[:40], size=(160, 120), trail=20)))
    assert np.array_equal(frames, streamed)


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_camera_follows_the_walker(skel07, walk07, projection):
    """The walker crosses 3.6 m but stays near the middle of the picture."""
    out = render_stick_figure(skel07, walk07.values[::45], size=(160, 120), trail=0, projection=projection)
    for img in out:
        ys, xs = np.nonzero(np.all(img < 80, axis=-1))
        assert 40 < xs.mean() < 120 and 20 < ys.mean() < 100


def test_single_frame_and_errors(skel07, walk07):
    one = render_stick_figure(skel07, walk07.values[0], size=(64, 48))
    assert one.shape == (1, 48, 64, 3)
    with pytest.raises(ParameterError, match="size"):
        render_stick_figure(skel07, walk07.values[:2], size=(64,))
    with pytest.raises(ParameterError, match="projection"):
        render_stick_figure(skel07, walk07.values[:2], projection="fisheye")


def test_errors_before_iteration(skel07, walk07):
    with pytest.raises(ParameterError, match="fov"):
        iter_stick_figure(skel07, walk07.values[:2], fov=0.0)
