import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from chaosynth.errors import ParameterError
from chaosynth.texture.patches import PatchGrid, split, stitch


@settings(max_examples=50, deadline=None)
@given(
    st.integers(1, 70),
    st.integers(1, 70),
    st.integers(2, 30),
    st.integers(0, 12),
    st.sampled_from([1, 3]),
    st.integers(0, 2**31 - 1),
)
def test_split_then_stitch_is_identity(h, w, patch, overlap, c, seed):
    overlap = min(overlap, patch - 1)
    frames = np.random.default_rng(seed).integers(0, 256, size=(3, h, w, c)).astype(np.uint8)
    grid = PatchGrid(h, w, patch=patch, overlap=overlap)
    parts = split(frames, grid)
    covered = np.zeros((h, w), dtype=int)
    for y0, y1, x0, x1 in grid.boxes():
        covered[y0:y1, x0:x1] += 1
    assert covered.min() >= 1  # every pixel, edges included, belongs to a patch
    back = stitch([p.astype(np.float32) for p in parts], grid)
    np.testing.assert_allclose(back, frames, atol=1e-3)


def test_tiling_keeps_small_edge_patches():
    grid = PatchGrid(60, 52, patch=25, overlap=0)
    sizes = {(y1 - y0, x1 - x0) for (y0, y1, x0, x1) in grid.boxes()}
    assert (10, 2) in sizes and (25, 25) in sizes
    xs, ys = grid.border_lines()
    assert xs == [25, 50] and ys == [25, 50]


def test_feather_weights_ramp_only_inside_the_image():
    grid = PatchGrid(64, 64, patch=25, overlap=10)
    w = grid.weight(grid.boxes()[0])
    assert w[0, 0] == 1.0  # image corner: no neighbour, flat
    assert w[-1, -1] < 0.1 and np.all(np.diff(w[0, 15:]) < 0)


def test_variance_is_preserved_where_patches_disagree(rng):
    grid = PatchGrid(1, 40, patch=25, overlap=10)
    t = 400
    parts = [rng.standard_normal((t, 1, 25, 1)).astype(np.float32) * 10 + 100 for _ in grid.boxes()]
    out = stitch(parts, grid)
    sd = out[:, 0, :, 0].std(axis=0)
    assert np.all(sd > 8.5) and np.all(sd < 11.5)  # independent patches: without the gain ~7 in the middle


def test_bad_grid_arguments():
    with pytest.raises(ParameterError, match="overlap"):
        PatchGrid(10, 10, patch=5, overlap=5)
