import numpy as np
import pytest

from chaosynth.embedding import estimate_embedding
from chaosynth.embedding.fnn import cao_curves, choose_dim_cao, choose_dim_fnn, false_nearest_neighbours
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


def _fnn_brute(x, lag, max_dim, theiler, rtol=10.0, atol=2.0):
    """Kennel's test written out directly: float64, one dimension at a time."""
    t = x.size
    out = np.full(max_dim, np.nan)
    sd = x.std()
    for d in range(1, max_dim + 1):
        m = t - d * lag
        if m < 2:
            break
        v = np.stack([x[k * lag : k * lag + m] for k in range(d)], axis=1)
        d2 = ((v[:, None, :] - v[None, :, :]) ** 2).sum(axis=2)
        d2[np.abs(np.arange(m)[:, None] - np.arange(m)[None, :]) <= theiler] = np.inf
        nn = d2.argmin(axis=1)
        r2 = d2[np.arange(m), nn]
        delta = np.abs(x[d * lag : d * lag + m] - x[d * lag + nn])
        eps2 = (1e-6 * sd) ** 2
        out[d - 1] = np.mean((delta**2 > rtol**2 * (r2 + eps2)) | (r2 + delta**2 > (atol * sd) ** 2))
    return out


@pytest.mark.parametrize("lag,theiler", [(1, 1), (3, 3), (2, 0), (5, 9)])
def test_batched_sweep_matches_kennels_test_written_out(rng, lag, theiler):
    x = rng.standard_normal((40, 100)).cumsum(axis=1)
    got = false_nearest_neighbours(x, lag, 8, theiler=theiler)
    stopped = false_nearest_neighbours(x, lag, 8, theiler=theiler, stop_below=0.3)
    for i in range(40):
        np.testing.assert_array_equal(got[i], _fnn_brute(x[i], lag, 8, theiler))
        ok = ~np.isnan(stopped[i])
        np.testing.assert_array_equal(stopped[i, ok], got[i, ok])
        below = np.flatnonzero(got[i] < 0.3)
        assert ok.sum() == (below[0] + 1 if below.size else np.isfinite(got[i]).sum())


def test_cao_of_a_series_does_not_depend_on_its_batch(rng):
    x = rng.standard_normal((6, 100)).cumsum(axis=1)
    alone = cao_curves(x, 2, 8)[0]
    with_const = cao_curves(np.vstack([np.full((1, 100), 2.0), x]), 2, 8)[0]
    np.testing.assert_array_equal(with_const[1:], alone)
    assert np.isfinite(alone[:, :5]).all()
