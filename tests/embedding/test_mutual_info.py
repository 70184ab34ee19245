import numpy as np
import pytest

import series_data  # the series benchmarks' data (benchmarks/ is on pytest's path)
from chaosynth.embedding.mutual_info import choose_lag, delayed_mutual_information
from chaosynth.errors import ParameterError
from signals import henon_x, lorenz_x


@pytest.fixture(scope="module")
def lorenz():
    return lorenz_x(10_000)


def test_lorenz_lag_is_first_minimum_near_17(lorenz):
    mi = delayed_mutual_information(lorenz, 60)
    choice = choose_lag(mi, n_samples=lorenz.size)
    assert 15 <= choice.lags[0] <= 19
    assert choice.rules[0] == "first-minimum"


def test_henon_has_no_real_minimum_and_reports_fallback():
    h = henon_x(5000)
    mi = delayed_mutual_information(h, 40)
    choice = choose_lag(mi, n_samples=h.size)
    assert choice.rules[0] == "mi-decay"
    assert choice.lags[0] <= 5


def test_mi_is_entropy_at_lag_zero_and_decreases_for_noise(rng):
    x = rng.standard_normal(4000)
    mi = delayed_mutual_information(x, 5, bins=8)
    assert mi[0, 0] > 1.5  # entropy of 8 roughly gaussian boxes, nats
    assert np.all(mi[0, 1:] < 0.02)


def test_batched_equals_one_at_a_time(rng):
    x = rng.standard_normal((7, 300)).cumsum(axis=1)
    x[3] = 5.0  # a constant series in the batch
    batch = delayed_mutual_information(x, 20)
    for i in range(7):
        single = delayed_mutual_information(x[i], 20)
        np.testing.assert_allclose(batch[i], single[0])
    lags = choose_lag(batch, n_samples=300)
    assert lags.rules[3] == "constant" and lags.lags[3] == 1
    assert np.all(batch[3] == 0)


def test_bad_arguments_name_themselves():
    with pytest.raises(ParameterError, match="max_lag"):
        delayed_mutual_information(np.arange(10.0), 20)
    with pytest.raises(ParameterError, match="NaN"):
        delayed_mutual_information(np.array([1.0, np.nan, 2, 3, 4]), 2)


def test_flat_bottom_moves_to_its_earliest_lag():
    from chaosynth.embedding.mutual_info import noise_sd

    n, b = 1000, 16
    sd = noise_sd(n, b)
    # lags 0..9: a decay into a flat bottom (lags 4..6 within 1 sd of the minimum at 6), then a rise
    mi = np.array([3.0, 1.0, 0.6, 0.3 + 5 * sd, 0.3 + sd, 0.3 + 0.5 * sd, 0.3, 0.5, 0.7, 0.9])
    strict = choose_lag(mi, n_samples=n, bins=b, flat_tol=0.0)
    assert strict.lags[0] == 6 and strict.minima[0] == 6
    flat = choose_lag(mi, n_samples=n, bins=b)  # default band: 2 sd
    assert flat.lags[0] == 4 and flat.minima[0] == 6 and flat.rules[0] == "first-minimum"
    assert choose_lag(mi, n_samples=n, bins=b, flat_tol=6.0, flat_frac=1.0).lags[0] == 3
    # ... but never wider than flat_frac (5%) of the curve's fall I(1) - min I = 0.7
    assert choose_lag(mi, n_samples=n, bins=b, flat_tol=6.0).lags[0] == 4
    assert choose_lag(mi, n_samples=n, bins=b, flat_tol=6.0, flat_frac=0.5 * sd / 0.7).lags[0] == 5
    # the band is measured in the estimator's noise: 10x the samples, a 10x narrower band
    assert choose_lag(mi, n_samples=10 * n, bins=b, flat_tol=2.0 * 10).lags[0] == 4
    assert choose_lag(mi, n_samples=10 * n, bins=b).lags[0] == 6


@pytest.mark.parametrize("n", [5000, 10_000])
def test_lorenz_issue_protocol_picks_17_not_20(n):
    x = series_data.lorenz(n)  # issue #13's protocol: RK4 from (1, 1, 1), dt 0.01, 1,000 transient steps dropped
    mi = delayed_mutual_information(x, 100)
    assert choose_lag(mi, n_samples=n, flat_tol=0.0).lags[0] == 20  # the far end of the flat bottom
    c = choose_lag(mi, n_samples=n)
    assert c.lags[0] == 17 and c.minima[0] == 20
