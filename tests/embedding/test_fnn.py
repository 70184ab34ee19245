import numpy as np
import pytest

from chaosynth.embedding.fnn import cao_curves, choose_dim_cao, choose_dim_fnn, false_nearest_neighbours
from chaosynth.embedding import estimate_embedding
from signals import henon_x, lorenz_x


@pytest.fixture(scope="module")
def lorenz():
    return lorenz_x(10_000)


def test_lorenz_dimension_3_fnn_and_cao(lorenz):
    f = false_nearest_neighbours(lorenz, 17, 6)
    assert choose_dim_fnn(f, threshold=0.01).dims[0] == 3
    e1, _ = cao_curves(lorenz, 17, 7)
    assert choose_dim_cao(e1).dims[0] == 3


def test_henon_dimension_2_with_lag_1():
    h = henon_x(3000)
    est = estimate_embedding(h[:, None], lags=1, fnn_threshold=0.01)
    assert est.dims[0] == 2
    est = estimate_embedding(h[:, None], lags=1, dim_method="cao")
    assert est.dims[0] == 2


def test_dense_and_tree_paths_agree():
    h = henon_x(1200)
    dense = false_nearest_neighbours(h, 1, 5, dense_limit=5000)
    tree = false_nearest_neighbours(h, 1, 5, dense_limit=100)
    np.testing.assert_allclose(dense, tree, atol=2e-3)


def test_batched_equals_one_at_a_time(rng):
    x = rng.standard_normal((9, 120)).cumsum(axis=1)
    lags = np.array([1, 2, 3, 1, 2, 3, 4, 4, 1])
    batch = false_nearest_neighbours(x, lags, 6)
    for i in range(9):
        np.testing.assert_array_equal(batch[i], false_nearest_neighbours(x[i], lags[i], 6)[0])
    e1b, e2b = cao_curves(x, lags, 6)
    for i in range(9):
        e1, e2 = cao_curves(x[i], lags[i], 6)
        np.testing.assert_array_equal(e1b[i], e1[0])


def test_early_stop_keeps_the_curve_until_it_stops(rng):
    x = rng.standard_normal((5, 150)).cumsum(axis=1)
    full = false_nearest_neighbours(x, 2, 8)
    stopped = false_nearest_neighbours(x, 2, 8, stop_below=0.05)
    ok = ~np.isnan(stopped)
    np.testing.assert_array_equal(stopped[ok], full[ok])
    assert choose_dim_fnn(full).dims.tolist() == choose_dim_fnn(stopped).dims.tolist()


def test_duplicates_and_constant_series_give_no_nan():
    periodic = np.tile(np.array([0.0, 1.0, 2.0, 1.0]), 40)  # exact repeats: zero distances
    f = false_nearest_neighbours(periodic, 1, 4)
    assert np.isfinite(f[0, :3]).all()
    e1, e2 = cao_curves(periodic, 1, 4)
    assert not np.isnan(e1[0, 0])
    const = np.full((1, 100), 3.0)
    est = estimate_embedding(np.vstack([const, periodic[None, :100]]).T)
    assert est.constant.tolist() == [True, False]
    assert est.dims[0] == 1 and est.dim_rules[0] == "constant"
