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


@pytest.mark.parametrize(
    "option, value",
    [
        ("univariate", "no"),
        ("consistent", 1),
        ("auto", "yes"),
        ("branch", None),
        ("local_linear", "false"),
        ("no_stall", 0.0),
        ("dim_method", "kennel"),
        ("seed", -1),
        ("seed", 1.5),
    ],
)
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


# ------------------------------------------------------------------ summary()
def test_summary_reports_the_fitted_embedding():
    from chaosynth.predict.base import ModelSummary

    s = paper_signals()["sine"]
    x = np.column_stack([s, np.full(len(s), 3.0)])[:200]
    p = make_predictor("kernel", lags=[3, 2, 1], dims=[4, 3, 2], neighbours=5, bandwidth=0.75).fit(x)
    summ = p.summary()
    assert isinstance(summ, ModelSummary) and summ.method == "kernel"
    assert summ.estimate.lags.tolist() == [3, 2, 1] and summ.estimate.dims.tolist() == [4, 3, 1]  # constant: d 1
    assert summ.estimate.constant.tolist() == [False, False, True]
    assert summ.active.tolist() == [True, True, False]  # the constant channel is carried
    assert summ.layout.lags.tolist() == [3, 2] and summ.layout.dims.tolist() == [4, 3]
    assert (summ.layout.width, summ.layout.span) == (7, 9)
    assert summ.attractor_rows == 200 - 9 - 1  # rows with a successor
    assert (summ.neighbours, summ.bandwidth) == (5, 0.75)
    assert summ.cap.n_capped == 0 and summ.selection is None
    assert (summ.no_stall, summ.stall_window, summ.stall_memory, summ.loop_period) == (True, 2, 1, None)


def test_summary_of_a_short_input_reports_the_span_cap():
    s = paper_signals()["sine"][:40]
    summ = make_predictor("kernel", lags=5, dims=6).fit(s).summary()
    assert summ.cap.n_capped == 2 and summ.layout.span <= summ.cap.max_span < 25


def test_summary_of_a_constant_input_has_no_layout():
    summ = make_predictor("kernel").fit(np.ones((50, 2))).summary()
    assert summ.layout is None and summ.neighbours is None and summ.attractor_rows is None
    assert not summ.active.any()


def test_summary_before_fit_is_the_projects_error():
    with pytest.raises(ParameterError, match="not fitted"):
        make_predictor("kernel").summary()


# ---------------------------------------------------------------- attractor()
def test_attractor_gives_the_delay_rows_and_the_last_forecasts_states():
    t = np.arange(200)
    x = np.column_stack([np.sin(2 * np.pi * t / 23), np.full(len(t), 3.0)])
    p = make_predictor("kernel", lags=[3, 2], dims=[4, 1]).fit(x)
    rows, traj = p.attractor()
    layout = p.summary().layout
    assert rows.shape == (200 - layout.span, layout.width) and traj is None  # no forecast yet
    z = (x[:, 0] - x[:, 0].mean()) / x[:, 0].std()  # the active channel, standardised
    np.testing.assert_allclose(rows[-1], z[[-10, -7, -4, -1]], atol=1e-12)  # state of the last frame
    fc = p.forecast(6)
    rows2, traj = p.attractor()
    assert rows2 is rows and traj.shape == (6, layout.width)
    np.testing.assert_allclose(traj[-1, -1], (fc[-1, 0] - x[:, 0].mean()) / x[:, 0].std(), atol=1e-12)
    p.forecast(0)
    assert p.attractor()[1] is None  # a forecast of no steps visits no state


def test_attractor_before_fit_or_without_motion_is_the_projects_error():
    with pytest.raises(ParameterError, match="not fitted"):
        make_predictor("kernel").attractor()
    with pytest.raises(ParameterError, match="no channel moves"):
        make_predictor("kernel").fit(np.ones((50, 2))).attractor()


def test_baselines_summarise_their_method_only():
    x = paper_signals()["sine"][:100]
    for name in ("loop", "last", "lds", "pca-ar", "video-texture"):
        summ = make_predictor(name).fit(x).summary()
        assert summ.method == name and summ.estimate is None and summ.layout is None and not summ.no_stall


# ------------------------------------------------------------------ loop rule
def _walk(n=420, fps=120.0, seed=0):
    """Six channels of a stride of about 1.1 s whose phase and amplitude wander (no two cycles equal)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fps
    ph = 2 * np.pi * t / 1.1 + 0.05 * np.cumsum(rng.standard_normal(n)) / np.sqrt(fps)
    amp = 1 + 0.1 * np.sin(2 * np.pi * t / 2.9)
    x = np.column_stack([amp * np.sin(ph + k) + 0.3 * np.sin(2 * ph + 0.5 * k) for k in range(6)])
    return x + 0.01 * rng.standard_normal((n, 6))


def _mocap_kernel_options():
    from chaosynth import presets

    return dict(presets.MOCAP_PARAMS.kernel_options(), max_span_fraction=0.03)


def test_loop_option_equals_the_old_post_fit_rewrite():
    """loop=True gives the bytes of the rule mocap.pipeline.fit_series used to apply after fit."""
    from chaosynth.mocap.gait import gait_period
    from chaosynth.predict.no_stall import loop_window

    x, fps, opts = _walk(), 120.0, _mocap_kernel_options()
    looped = make_predictor("kernel", loop=True, **opts).fit(x)
    plain = make_predictor("kernel", **opts).fit(x)
    # the old rule: period from the moving columns (0.3-3 s), window by loop_window, memory span + 1
    period = gait_period(x[:, x.std(axis=0) > 0], fps) * fps
    ps = plain.summary()
    win = loop_window(period, ps.attractor_rows)
    assert win is not None and ps.attractor_rows > win + ps.neighbours
    rewritten = make_predictor(
        "kernel", **dict(opts, no_stall=True, stall_window=win, stall_memory=ps.layout.span + 1)
    ).fit(x)
    fa, fb = looped.forecast(800), rewritten.forecast(800)
    assert fa.tobytes() == fb.tobytes()
    summ = looped.summary()
    assert (summ.no_stall, summ.stall_window, summ.stall_memory) == (True, win, ps.layout.span + 1)
    assert summ.loop_period == pytest.approx(period, rel=1e-12) and abs(summ.loop_period - 132) < 3
    assert np.abs(fa - plain.forecast(800)).max() > 0.05  # the rule changes the continuation
    # the constructor settings are left as given
    assert (looped.no_stall, looped.stall_window, looped.stall_memory) == (True, 2, 1)


def test_loop_option_without_a_whole_period_changes_nothing():
    x, opts = _walk(n=120), _mocap_kernel_options()  # 120 frames: less than one 132-frame stride
    looped = make_predictor("kernel", loop=True, loop_periods=(125.0, 360.0), **opts).fit(x)
    plain = make_predictor("kernel", **opts).fit(x)
    summ = looped.summary()
    assert (summ.stall_window, summ.stall_memory) == (2, 1) and np.isnan(summ.loop_period)
    np.testing.assert_array_equal(looped.forecast(200), plain.forecast(200))


@pytest.mark.parametrize("value", [(3.0,), (5.0, 2.0), "ab", (0.0, 10.0)])
def test_loop_periods_are_checked(value):
    with pytest.raises(ParameterError, match="loop_periods"):
        make_predictor("kernel", loop_periods=value)


def test_loop_and_stall_window_are_checked():
    with pytest.raises(ParameterError, match="loop"):
        make_predictor("kernel", loop="yes")
    with pytest.raises(ParameterError, match="stall_window"):
        make_predictor("kernel", stall_window=-1)


# ------------------------------------------------------------------ branch, consistent=False
def _two_futures(seed=0):
    """State 0.5 is followed by 1.0 in half the cycles and by 0.0 in the other half."""
    rng = np.random.default_rng(seed)
    base = np.tile([0.5, 1.0, 0.5, 0.0], 60)
    x = (base + 0.002 * rng.standard_normal(base.size))[:, None]
    starts = [i for i in range(len(x) - 1) if base[i] == 0.5][-10:]
    return x, starts


def test_branch_keeps_to_one_future():
    x, starts = _two_futures()
    opts = dict(lags=1, dims=1, standardize="none", clip=None, no_stall=False, bandwidth=400.0)
    one = make_predictor("kernel", branch=True, **opts).fit(x)
    blend = make_predictor("kernel", branch=False, **opts).fit(x)
    p1 = np.array([one.forecast(1, start=s)[0, 0] for s in starts])
    p0 = np.array([blend.forecast(1, start=s)[0, 0] for s in starts])
    # with branch every prediction is one of the two futures ...
    assert np.all(np.minimum(np.abs(p1), np.abs(p1 - 1.0)) < 0.02)
    # ... without it the neighbours of both futures are averaged into values neither produces
    assert np.sum(np.minimum(np.abs(p0), np.abs(p0 - 1.0)) > 0.2) >= 3


def test_branch_changes_nothing_when_the_futures_agree():
    t = np.arange(200)  # a whole-sample period: the neighbours are exact repeats, their proposals equal
    s = np.stack([np.sin(2 * np.pi * t / 25), np.cos(2 * np.pi * t / 25)], 1)
    a = make_predictor("kernel", branch=True).fit(s).forecast(100)
    b = make_predictor("kernel", branch=False).fit(s).forecast(100)
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_consistent_rows_are_delayed_copies_and_free_rows_are_not():
    from signals import henon_x

    x = henon_x(400)[:, None]
    opts = dict(lags=1, dims=3, standardize="none", no_stall=False)
    cons = make_predictor("kernel", consistent=True, **opts).fit(x)
    free = make_predictor("kernel", consistent=False, **opts).fit(x)
    fc, ff = cons.forecast(30), free.forecast(30)
    mean = x.mean()
    # consistent: every state row is (f[i-2], f[i-1], f[i]) of the forecast itself
    np.testing.assert_allclose(
        cons.trajectory_[2:], np.column_stack([fc[:-2, 0], fc[1:-1, 0], fc[2:, 0]]) - mean, atol=1e-12
    )
    # free (the paper's iteration): the newest coordinate is the forecast, the older ones are predicted too
    np.testing.assert_allclose(free.trajectory_[:, -1], ff[:, 0] - mean, atol=1e-12)
    older = np.column_stack([ff[:-2, 0], ff[1:-1, 0]]) - mean
    assert np.abs(free.trajectory_[2:, :2] - older).max() > 1e-3
    # both follow the map for the first step (same neighbours, same row)
    assert abs(fc[0, 0] - ff[0, 0]) < 1e-12


def test_free_rows_replay_a_whole_period():
    t = np.arange(300)
    s = np.stack([np.sin(2 * np.pi * t / 25), np.cos(2 * np.pi * t / 25)], 1)
    f = make_predictor("kernel", consistent=False).fit(s[:150]).forecast(150)
    np.testing.assert_allclose(f, s[150:], atol=1e-9)
