import numpy as np
import pytest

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
