"""chaosynth.metrics.edges.straight_edges on constructed inputs whose answer is known."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth import metrics as M
from chaosynth.errors import ParameterError


@pytest.fixture
def noise(rng):
    """Uniform noise in 0..100 (room to brighten a region without clipping), 6 frames of 64x64."""
    return rng.integers(0, 101, (6, 64, 64)).astype(np.uint8)


def test_the_source_against_itself_scores_one(noise):
    res = M.straight_edges(noise, noise)
    assert res["straight_edges"] == res["straight_edges_rows"] == res["straight_edges_columns"] == 1.0
    assert res["straight_edges_length"] == 5  # round(64 / 12)


def test_a_rectangle_of_another_brightness_raises_both_directions(noise):
    syn = noise.copy()
    syn[:, 16:40, 20:44] += 100  # a bright piece with straight sides in every frame
    res = M.straight_edges(noise, syn)
    assert res["straight_edges_rows"] > 1.2 and res["straight_edges_columns"] > 1.2
    assert res["straight_edges"] == max(res["straight_edges_rows"], res["straight_edges_columns"])


def test_a_horizontal_edge_counts_only_along_rows(noise):
    syn = noise.copy()
    syn[:, 32:] += 100  # the lower half brighter: one straight horizontal edge
    res = M.straight_edges(noise, syn)
    assert res["straight_edges_rows"] > 1.2
    assert res["straight_edges_columns"] == pytest.approx(1.0, abs=0.05)


def test_a_slanted_edge_is_not_straight(noise):
    """The same step along a 45-degree line: one strong step per pixel row, no run."""
    syn = noise.copy()
    yy, xx = np.mgrid[:64, :64]
    syn[:, xx > yy] += 100
    res = M.straight_edges(noise, syn)
    assert res["straight_edges"] < 1.2  # a run now and then, where noise beside the step is strong too
    square = noise.copy()
    square[:, 16:40, 20:44] += 100
    assert M.straight_edges(noise, square)["straight_edges"] > 3 * res["straight_edges"]


def test_edges_the_source_has_cancel(noise):
    src = noise.copy()
    src[:, 16:40, 20:44] += 100  # the source has the rectangle too
    syn = np.roll(src, 1, axis=0)  # other frames, the same edges
    assert M.straight_edges(src, syn)["straight_edges"] == pytest.approx(1.0, abs=0.05)


def test_colour_uses_luma_and_the_length_grows_with_the_frame(rng):
    src = rng.integers(0, 101, (3, 192, 200, 3)).astype(np.uint8)
    syn = src.copy()
    syn[:, 50:120, 60:140] += 100
    res = M.straight_edges(src, syn)
    assert res["straight_edges_length"] == 16
    assert res["straight_edges"] > 1.2
    assert M.straight_edges(src, syn, length=300)["straight_edges"] == 1.0  # no run that long anywhere


def test_the_floor_bounds_a_direction_the_source_lacks():
    src = np.zeros((3, 32, 32), np.uint8)
    src[:, :, 16:] = 200  # one vertical edge: columns only
    syn = src.copy()
    syn[:, 16:] = 255 - syn[:, 16:]  # adds a horizontal edge the source has none of
    res = M.straight_edges(src, syn)
    assert np.isfinite(res["straight_edges_rows"]) and res["straight_edges_rows"] > 1.2
    assert res["straight_share_source_rows"] == 0.0
    assert M.straight_edges(src, syn, floor=0)["straight_edges_rows"] is None  # inf, made JSON-safe


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"quantile": 1.0}, "quantile"), ({"floor": -1}, "floor"), ({"length": 1}, "length")],
)
def test_bad_options_name_the_argument(noise, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        M.straight_edges(noise, noise, **kwargs)


def test_frames_of_another_size_are_refused(noise):
    with pytest.raises(ParameterError, match="synth"):
        M.straight_edges(noise, noise[:, :32])
