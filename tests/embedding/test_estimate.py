"""estimate_embedding (chaosynth.embedding.estimate): per-channel lag and dimension in one batched pass."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.embedding.estimate import constant_channels, default_max_lag, estimate_embedding
from chaosynth.errors import ParameterError


def _sine(n: int, period: float, noise: float = 0.0, seed: int = 0) -> np.ndarray:
    t = np.arange(n)
    return np.sin(2 * np.pi * t / period) + np.random.default_rng(seed).normal(0.0, noise, n)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_noisy_sine_lag_is_a_quarter_period(seed):
    # x(t + P/4) is the cosine: the least information about x(t) before the curve rises again at P/2
    est = estimate_embedding(_sine(4000, 40, noise=0.1, seed=seed)[:, None])
    assert 8 <= est.lags[0] <= 12 and est.lag_rules[0] == "first-minimum"
    assert est.mi.shape == (1, default_max_lag(4000) + 1)
    assert int(np.argmax(est.mi[0, 15:26])) + 15 == 20  # the MI peaks again at half a period


@pytest.mark.parametrize("period", [40, 80])
def test_sine_at_a_quarter_period_unfolds_in_two_dimensions(period):
    # d = 1 folds the two half-waves onto each other (false neighbours); d = 2 is the circle
    est = estimate_embedding(_sine(1000, period)[:, None], lags=period // 4)
    assert est.dims[0] == 2 and est.dim_rules[0] == "fnn-threshold" and est.lag_rules[0] == "given"
    assert est.dim_curve[0, 0] > 0.05 > est.dim_curve[0, 1]
    assert estimate_embedding(_sine(1000, period)[:, None], lags=period // 4, dim_method="cao").dims[0] == 2


def test_channels_are_estimated_independently():
    rng = np.random.default_rng(5)
    t = np.arange(1200)
    x = np.column_stack(
        [
            _sine(1200, 40, noise=0.1, seed=5),
            np.full(1200, 2.0),
            np.sin(2 * np.pi * t / 25) ** 3,
            rng.standard_normal(1200).cumsum(),
        ]
    )
    est = estimate_embedding(x)
    for j in range(x.shape[1]):
        one = estimate_embedding(x[:, j : j + 1])
        assert (one.lags[0], one.dims[0]) == (est.lags[j], est.dims[j])
        assert (one.lag_rules[0], one.dim_rules[0]) == (est.lag_rules[j], est.dim_rules[j])
        np.testing.assert_array_equal(one.mi[0], est.mi[j])
    assert est.constant.tolist() == [False, True, False, False]
    assert (est.lags[1], est.dims[1], est.lag_rules[1], est.dim_rules[1]) == (1, 1, "constant", "constant")


def test_given_values_broadcast_and_skip_their_estimate():
    x = np.column_stack([_sine(300, 20), _sine(300, 30), np.zeros(300)])
    est = estimate_embedding(x, lags=3, dims=[2, 4, 5])
    assert est.lags.tolist() == [3, 3, 1] and est.dims.tolist() == [2, 4, 1]  # the constant channel: 1 and 1
    assert est.lag_rules.tolist() == ["given", "given", "constant"] and est.dim_rules.tolist() == est.lag_rules.tolist()
    assert est.mi is None and est.dim_curve is None and est.lags.dtype == np.int64
    lean = estimate_embedding(x[:, :2], keep_curves=False)
    full = estimate_embedding(x[:, :2])
    assert lean.mi is None and lean.dim_curve is None
    assert lean.lags.tolist() == full.lags.tolist() and lean.dims.tolist() == full.dims.tolist()


def test_defaults_and_constant_channels():
    assert [default_max_lag(n) for n in (4, 8, 100, 400, 10_000)] == [2, 2, 25, 100, 100]
    x = np.column_stack([np.full(10, 1e6), np.full(10, 1e6) + np.arange(10), np.zeros(10)])
    assert constant_channels(x).tolist() == [True, False, True]


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        (dict(lags=[1, 2]), "lags: give one value or one per channel"),
        (dict(dims=0), "dims: every value must be >= 1"),
        (dict(dim_method="pca"), "dim_method"),
        (dict(max_dim=0), "max_dim"),
        (dict(max_lag=1), "max_lag"),
        (dict(max_lag=98), "max_lag"),
    ],
)
def test_bad_options_name_themselves(kwargs, needle):
    with pytest.raises(ParameterError, match=needle):
        estimate_embedding(np.column_stack([_sine(100, 9)] * 3), **kwargs)


def test_too_short_or_not_finite():
    with pytest.raises(ParameterError, match="at least 8"):
        estimate_embedding(np.arange(7.0))
    with pytest.raises(ParameterError, match="NaN"):
        estimate_embedding(np.r_[np.arange(20.0), np.nan])
