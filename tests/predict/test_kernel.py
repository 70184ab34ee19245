import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.predict import make_predictor
from chaosynth.predict.kernel import kernel_weights
from signals import paper_signals


def nrmse(pred, truth):
    return float(np.sqrt(np.mean((pred - truth) ** 2)) / truth.std())


@pytest.mark.parametrize("name,limit", [("sine", 0.01), ("triangle", 0.02)])
def test_paper_fig5_continuation(name, limit):
    s = paper_signals()[name]
    p = make_predictor("kernel", local_linear=True).fit(s[:200])
    assert nrmse(p.forecast(400), s[200:600]) < limit


def test_paper_fig5_ramp_is_exact_but_for_wrap_ambiguities():
    s = paper_signals()["ramp"]
    f = make_predictor("kernel", local_linear=True).fit(s[:200]).forecast(400)
    err = np.abs(f - s[200:600]).max(axis=1)
    # a sample sitting exactly at the wrap can land on either side; at most 2 do
    assert (err > 0.05).sum() <= 2
    assert np.median(err) < 1e-3


def test_whole_period_is_replayed_exactly():
    t = np.arange(300)
    s = np.stack([np.sin(2 * np.pi * t / 25), np.sign(np.sin(2 * np.pi * t / 25 + 0.3))], 1)
    f = make_predictor("kernel").fit(s[:150]).forecast(150)
    np.testing.assert_allclose(f, s[150:], atol=1e-9)


def test_weights_do_not_underflow_when_all_neighbours_are_far():
    d2 = np.array([1e6, 1.1e6, 4e6])
    for kernel in ("gaussian", "epanechnikov"):
        w = kernel_weights(d2, 1e-3, kernel)
        assert np.isfinite(w).all() and abs(w.sum() - 1) < 1e-12 and w[0] >= w[-1]


def test_bandwidth_scale_free():
    s = paper_signals()["sine"]
    for mode in ("none", "global", "channel"):
        a = make_predictor("kernel", standardize=mode).fit(s[:200]).forecast(50)
        b = make_predictor("kernel", standardize=mode).fit(1000 * s[:200] + 5).forecast(50)
        np.testing.assert_allclose(a, (b - 5) / 1000, atol=1e-9)


def test_constant_channel_is_carried_and_univariate_runs():
    s = paper_signals()["sine"]
    x = np.column_stack([s, np.full(len(s), 7.0)])
    for uni in (False, True):
        f = make_predictor("kernel", univariate=uni).fit(x[:200]).forecast(100)
        assert np.all(f[:, 2] == 7.0)
        assert nrmse(f[:, :2], x[200:300, :2]) < 0.2


def test_auto_tuning_reports_its_choice():
    s = paper_signals()["triangle"]
    p = make_predictor("kernel", auto=True).fit(s[:200])
    assert (p.neighbours_, p.bandwidth_) in p.loo_table_
    assert p.loo_table_[(p.neighbours_, p.bandwidth_)] == min(p.loo_table_.values())


def test_start_before_first_state_is_an_error():
    s = paper_signals()["sine"]
    p = make_predictor("kernel", lags=5, dims=4).fit(s[:200])
    with pytest.raises(ParameterError, match="start"):
        p.forecast(5, start=3)
    assert p.forecast(5, start=15).shape == (5, 2)


def test_deterministic():
    s = paper_signals()["triangle"]
    a = make_predictor("kernel").fit(s[:200]).forecast(100)
    b = make_predictor("kernel").fit(s[:200]).forecast(100)
    np.testing.assert_array_equal(a, b)


def test_santa_fe_laser_beats_persistence(samples):
    from chaosynth.embedding import estimate_embedding
    from chaosynth.io.series import read_series

    x = read_series(samples / "laser.dat").values
    est = estimate_embedding(x[:4000])
    assert 1 <= est.lags[0] <= 4 and 3 <= est.dims[0] <= 8  # known: lag ~2, dimension 3-5
    model = make_predictor("kernel").fit(x[:4000])
    err = {1: [], 10: []}
    pers = {1: [], 10: []}
    for o in range(4000, 9000, 100):
        f = model.forecast_from(x[:o], 10)
        for h in (1, 10):
            err[h].append(f[h - 1, 0] - x[o + h - 1, 0])
            pers[h].append(x[o - 1, 0] - x[o + h - 1, 0])
    for h in (1, 10):
        assert np.sqrt(np.mean(np.square(err[h]))) < 0.6 * np.sqrt(np.mean(np.square(pers[h])))


@pytest.mark.parametrize("option, value", [("univariate", "no"), ("consistent", 1), ("auto", "yes"),
                                           ("branch", None), ("local_linear", "false"), ("no_stall", 0.0),
                                           ("dim_method", "kennel"), ("seed", -1), ("seed", 1.5)])
def test_kernel_options_are_checked_alike(option, value):
    from chaosynth.errors import ParameterError
    from chaosynth.predict import make_predictor

    with pytest.raises(ParameterError, match=option):
        make_predictor("kernel", **{option: value})


def test_forecast_before_fit_is_the_projects_error():
    from chaosynth.errors import ParameterError
    from chaosynth.predict import make_predictor

    model = make_predictor("kernel")
    with pytest.raises(ParameterError, match="not fitted"):
        model.forecast(3)
    with pytest.raises(ParameterError, match="not fitted"):
        model.forecast_from(np.zeros((10, 1)), 3)
