"""Tests of the baseline predictors: LDS variants, PCA + AR, loop/last, video textures."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from chaosynth.errors import ParameterError
from chaosynth.predict import Predictor, available_methods, make_predictor
from chaosynth.predict.lds import LDSPredictor, clip_spectral_radius
from chaosynth.predict.linear import PCAARPredictor, pca_basis
from chaosynth.predict.naive import LastFramePredictor, LoopPredictor
from chaosynth.predict.video_texture import (
    VideoTexturePredictor,
    binomial_taps,
    filter_distances,
    frame_distances,
)

BASELINES = [
    "lds",
    "lds-stable",
    "lds-noisefree",
    "lds-det",
    "pca-ar",
    "loop",
    "last",
    "video-texture",
]
RANDOM = ["lds", "lds-stable", "pca-ar", "video-texture"]


def rot(r: float, theta: float) -> np.ndarray:
    return r * np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])


def simulate_lds(a, c, steps, rng, *, s0, process=0.0, observation=0.0):
    s = np.asarray(s0, dtype=float)
    states = []
    for _ in range(steps):
        states.append(s)
        s = a @ s + process * rng.standard_normal(a.shape[0])
    x = np.array(states) @ c.T
    return x + observation * rng.standard_normal(x.shape)


@pytest.fixture
def clip(rng):
    """A smooth, full-rank (40, 12) clip."""
    t = np.arange(40)
    basis = np.column_stack([np.cos(0.31 * t), np.sin(0.31 * t), np.cos(0.77 * t), 0.01 * t])
    return basis @ rng.standard_normal((4, 12)) + 0.05 * rng.standard_normal((40, 12))


@pytest.fixture
def periodic(rng):
    """Period-10 clip repeated 5 times with a little noise: (50, 30)."""
    base = rng.standard_normal((10, 30))
    return np.tile(base, (5, 1)) + 1e-3 * rng.standard_normal((50, 30))


# ---------------------------------------------------------------------------- common


def test_all_baselines_registered():
    assert set(BASELINES) <= set(available_methods())


@pytest.mark.parametrize("name", BASELINES)
def test_make_predictor_and_protocol(name, clip):
    p = make_predictor(name)
    assert isinstance(p, Predictor)
    assert p.name == name
    assert p.fit(clip) is p
    out = p.forecast(7)
    assert out.shape == (7, clip.shape[1])
    assert out.dtype == np.float64
    assert np.all(np.isfinite(out))


@pytest.mark.parametrize("name", BASELINES)
def test_forecast_zero_steps(name, clip):
    out = make_predictor(name).fit(clip).forecast(0)
    assert out.shape == (0, clip.shape[1])


@pytest.mark.parametrize("name", BASELINES)
def test_start_handling(name, clip):
    p = make_predictor(name).fit(clip)
    t = clip.shape[0]
    np.testing.assert_array_equal(p.forecast(5), p.forecast(5, start=t - 1))
    np.testing.assert_array_equal(p.forecast(5, start=-1), p.forecast(5, start=t - 1))
    for bad in (t, t + 3, -t - 1):
        with pytest.raises(ParameterError, match="start"):
            p.forecast(3, start=bad)
    with pytest.raises(ParameterError, match="steps"):
        p.forecast(-1)


@pytest.mark.parametrize("name", BASELINES)
def test_start_changes_the_forecast(name, clip):
    p = make_predictor(name).fit(clip)
    assert not np.allclose(p.forecast(4, start=3), p.forecast(4, start=20))


@pytest.mark.parametrize("name", BASELINES)
def test_deterministic_with_seed(name, clip):
    a = make_predictor(name).fit(clip).forecast(30, start=10)
    p = make_predictor(name).fit(clip)
    np.testing.assert_array_equal(a, p.forecast(30, start=10))
    np.testing.assert_array_equal(a, p.forecast(30, start=10))  # repeated calls too


@pytest.mark.parametrize("name", RANDOM)
def test_seed_changes_random_predictors(name, periodic):
    a = make_predictor(name, seed=1).fit(periodic).forecast(60, start=5)
    b = make_predictor(name, seed=2).fit(periodic).forecast(60, start=5)
    assert not np.array_equal(a, b)


@pytest.mark.parametrize("name", BASELINES)
def test_forecast_before_fit(name):
    with pytest.raises(ParameterError, match="fit"):
        make_predictor(name).forecast(3)


@pytest.mark.parametrize("name", BASELINES)
def test_bad_input(name):
    x = np.ones((20, 3))
    x[4, 1] = np.nan
    with pytest.raises(ParameterError, match="x"):
        make_predictor(name).fit(x)
    with pytest.raises(ParameterError, match="x"):
        make_predictor(name).fit(np.ones((2, 3, 4)))


@pytest.mark.parametrize(
    "name, options, arg",
    [
        ("lds", {"n_components": 0}, "n_components"),
        ("lds", {"noise": "yes"}, "noise"),
        ("lds", {"seed": -1}, "seed"),
        ("lds", {"max_radius": 1.5}, "max_radius"),
        ("pca-ar", {"order": 0}, "order"),
        ("pca-ar", {"method": "burg"}, "method"),
        ("video-texture", {"sigma_scale": 0.0}, "sigma_scale"),
        ("video-texture", {"filter_taps": -1}, "filter_taps"),
        ("video-texture", {"alpha": 1.0}, "alpha"),
        ("video-texture", {"seed": 1.5}, "seed"),
    ],
)
def test_bad_options(name, options, arg):
    with pytest.raises(ParameterError, match=arg):
        make_predictor(name, **options)


@pytest.mark.parametrize("name", BASELINES)
def test_constant_clip(name):
    x = np.tile(np.arange(5.0), (30, 1))
    out = make_predictor(name).fit(x).forecast(10)
    np.testing.assert_allclose(out, np.tile(np.arange(5.0), (10, 1)), atol=1e-9)


@pytest.fixture(scope="module")
def wide():
    return np.random.default_rng(7).standard_normal((100, 100_000))


@pytest.mark.parametrize("name", BASELINES)
def test_memory_is_order_t_times_c(name, wide):
    # A C x C float64 matrix would be 80 GB; peak traced memory must stay a small
    # multiple of the (100, 100000) input (80 MB).
    tracemalloc.start()
    try:
        p = make_predictor(name).fit(wide)
        out = p.forecast(3)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert out.shape == (3, wide.shape[1])
    assert peak < 4 * wide.nbytes


# ---------------------------------------------------------------------------- PCA


def test_pca_basis_matches_svd(rng):
    x = rng.standard_normal((30, 200)) * np.linspace(3, 0.1, 200)
    b = pca_basis(x, 10)
    s = np.linalg.svd(x - x.mean(0), compute_uv=False)
    np.testing.assert_allclose(b.singular_values, s[:10], rtol=1e-10)
    np.testing.assert_allclose(b.components @ b.components.T, np.eye(10), atol=1e-10)
    np.testing.assert_allclose(b.states, (x - x.mean(0)) @ b.components.T, atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 12), st.integers(1, 30), st.integers(0, 2**31 - 1))
def test_pca_basis_caps_and_reconstructs(t, c, seed):
    x = np.random.default_rng(seed).standard_normal((t, c))
    b = pca_basis(x, 50)
    assert b.n_components <= min(t - 1, c)
    assert b.states.shape == (t, b.n_components) and b.components.shape == (b.n_components, c)
    # the full-rank basis reconstructs the clip
    np.testing.assert_allclose(b.reconstruct(b.states), x, atol=1e-8)


# ---------------------------------------------------------------------------- LDS


def test_lds_recovers_eigenvalues(rng):
    a = np.zeros((4, 4))
    a[:2, :2] = rot(0.98, 0.3)
    a[2:, 2:] = rot(0.95, 0.7)
    c = rng.standard_normal((50, 4))
    x = simulate_lds(a, c, 400, rng, s0=[5, 0, 5, 0], process=1e-2, observation=1e-4)
    p = LDSPredictor(n_components=4).fit(x)
    true = np.linalg.eigvals(a)
    assert p.A.shape == (4, 4) and p.eigenvalues.shape == (4,)
    for lam in true:
        assert np.min(np.abs(p.eigenvalues - lam)) < 1e-2
    # B is a square root of Q and the noise level is the process noise seen in state space
    np.testing.assert_allclose(p.B @ p.B.T, p.Q, atol=1e-12)


def test_lds_components_capped(rng):
    x = rng.standard_normal((8, 30))
    p = LDSPredictor(n_components=20).fit(x)
    assert p.A.shape == (7, 7)


def test_lds_stable_clips_unstable_dynamics(rng):
    a = np.zeros((4, 4))
    a[:2, :2] = rot(1.02, 0.3)
    a[2:, 2:] = rot(0.9, 1.0)
    c = rng.standard_normal((50, 4))
    x = simulate_lds(a, c, 200, rng, s0=np.ones(4), process=1e-2)
    plain = make_predictor("lds", n_components=4).fit(x)
    assert np.max(np.abs(plain.eigenvalues)) > 1.01  # the estimate is unstable ...
    assert np.max(np.abs(plain.forecast(1000))) > 1e6 * np.max(np.abs(x))  # ... and blows up
    for noise in (True, False):
        p = make_predictor("lds-stable", n_components=4, noise=noise).fit(x)
        assert np.all(np.abs(p.eigenvalues) <= 1.0)
        assert np.isrealobj(p.A)
        np.testing.assert_allclose(np.sort(np.abs(p.eigenvalues))[-2:], 0.999, rtol=1e-9)
        out = p.forecast(1000)
        assert np.all(np.isfinite(out))
        assert np.max(np.abs(out)) < 3 * np.max(np.abs(x))


def test_clip_spectral_radius_keeps_stable_part(rng):
    a = np.diag([1.5, -1.2, 0.5, 0.2])
    q, _ = np.linalg.qr(rng.standard_normal((4, 4)))
    a = q @ a @ q.T
    clipped = clip_spectral_radius(a, 0.9)
    ev = np.sort(np.linalg.eigvals(clipped).real)
    np.testing.assert_allclose(ev, [-0.9, 0.2, 0.5, 0.9], atol=1e-10)
    stable = q @ np.diag([0.5, 0.3, 0.1, 0.0]) @ q.T
    np.testing.assert_array_equal(clip_spectral_radius(stable, 0.9), stable)


def test_noise_free_lds_continues_sinusoids(rng):
    # whole periods in the 100 training frames, so the sample mean is the true mean
    # (the Doretto model has no intercept: a biased mean is not linear dynamics)
    t = np.arange(300)
    w1, w2 = 2 * np.pi * 3 / 100, 2 * np.pi * 7 / 100
    sources = np.column_stack([np.cos(w1 * t), np.sin(w1 * t + 0.4), 0.5 * np.cos(w2 * t + 1.0), 0.5 * np.sin(w2 * t)])
    x = sources @ rng.standard_normal((4, 20)) + 3.0
    train, future = x[:100], x[100:]
    for name in ("lds-noisefree", "lds-det"):
        p = make_predictor(name).fit(train)  # default n_components: capped at the rank, 4
        assert p.A.shape == (4, 4)
        out = p.forecast(200)
        np.testing.assert_allclose(out, future, atol=1e-6 * np.max(np.abs(x)))
    # from an earlier frame: the continuation is the clip itself
    out = make_predictor("lds-noisefree").fit(train).forecast(10, start=50)
    np.testing.assert_allclose(out, train[51:61], atol=1e-6)


def test_lds_noise_is_injected(clip):
    a = make_predictor("lds", n_components=3).fit(clip).forecast(20)
    b = make_predictor("lds-noisefree", n_components=3).fit(clip).forecast(20)
    assert not np.allclose(a, b)


# ---------------------------------------------------------------------------- PCA + AR


def test_pca_ar_recovers_ar2(rng):
    phi = np.array([1.5, -0.75])
    n = 1500
    s = np.zeros(n)
    for t in range(2, n):
        s[t] = phi[0] * s[t - 1] + phi[1] * s[t - 2] + rng.standard_normal()
    c = rng.standard_normal(30)
    x = s[:, None] * c + 0.01 * rng.standard_normal((n, 30))
    for method in ("ls", "yule-walker"):
        p = PCAARPredictor(n_components=1, order=2, method=method).fit(x)
        np.testing.assert_allclose(p.coefficients[0], phi, atol=0.05)
        # the score is s * |c|, driven by unit-variance innovations
        assert 0.9 < p.noise_std[0] / np.linalg.norm(c) < 1.1


def test_pca_ar_noise_free_is_ar_recursion(clip):
    p = PCAARPredictor(n_components=3, order=2, noise=False).fit(clip)
    out = p.forecast(5, start=20)
    s = p.basis.states
    a = p.coefficients
    expect = a[:, 0] * s[20] + a[:, 1] * s[19]
    np.testing.assert_allclose(out[0], p.basis.reconstruct(expect[None])[0])


def test_pca_ar_needs_enough_frames():
    with pytest.raises(ParameterError, match="order"):
        PCAARPredictor(order=3).fit(np.random.default_rng(0).standard_normal((6, 4)))


# ---------------------------------------------------------------------------- loop / last


def test_loop_repeats_clip_with_one_jump_per_repetition():
    t = np.arange(37)
    clip = np.column_stack([np.sin(0.1 * t), np.cos(0.1 * t), 0.05 * t])
    out = LoopPredictor().fit(clip).forecast(3 * 37)
    np.testing.assert_array_equal(out, np.tile(clip, (3, 1)))
    full = np.vstack([clip, out])
    step = np.linalg.norm(np.diff(full, axis=0), axis=1)
    wraps = np.arange(1, 4) * 37 - 1  # diff index between frame 36 and frame 0 of the next copy
    normal = np.delete(step, wraps)
    assert np.all(step[wraps] > 5 * normal.max())
    assert len(np.flatnonzero(step > 5 * normal.max())) == 3


def test_loop_from_start(clip):
    p = LoopPredictor().fit(clip)
    t = clip.shape[0]
    np.testing.assert_array_equal(p.indices(5, start=t - 3), [t - 2, t - 1, 0, 1, 2])
    np.testing.assert_array_equal(p.forecast(3, start=4), clip[5:8])


def test_last_repeats_start_frame(clip):
    p = LastFramePredictor().fit(clip)
    np.testing.assert_array_equal(p.forecast(6, start=11), np.tile(clip[11], (6, 1)))
    np.testing.assert_array_equal(p.forecast(2), np.tile(clip[-1], (2, 1)))


def test_naive_copy_training_data(clip):
    x = clip.copy()
    p = LoopPredictor().fit(x)
    x[:] = 0
    np.testing.assert_array_equal(p.forecast(2, start=0), clip[1:3])


# ---------------------------------------------------------------------------- video textures


def test_frame_distances_match_direct(rng):
    x = rng.standard_normal((15, 40)) + 100.0
    d = frame_distances(x)
    direct = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    np.testing.assert_allclose(d, direct, rtol=1e-9, atol=1e-9)


def test_filter_distances_binomial():
    offsets, w = binomial_taps(2)
    np.testing.assert_array_equal(offsets, [-2, -1, 0, 1])
    np.testing.assert_allclose(w, np.array([1, 3, 3, 1]) / 8)
    d = np.arange(36.0).reshape(6, 6)
    out = filter_distances(d, 2)
    expect = sum(wk * d[3 + k, 2 + k] for k, wk in zip(offsets, w))
    assert out[3, 2] == pytest.approx(expect)
    np.testing.assert_array_equal(filter_distances(d, 0), d)


def test_video_texture_transition_matrix(periodic):
    p = VideoTexturePredictor().fit(periodic)
    P = p.transition_matrix
    t = periodic.shape[0]
    assert P.shape == (t, t)
    np.testing.assert_allclose(P.sum(axis=1), 1.0)
    assert np.all(P >= 0)
    # the final frame is no dead end: it leads on, to a frame of the right phase
    assert P[t - 1, 0] == 0
    assert P[t - 1, np.arange(10, t, 10)].sum() > 0.99


def test_video_texture_jumps_keep_phase(periodic):
    p = VideoTexturePredictor(seed=3).fit(periodic)
    idx = p.indices(500)
    prev = np.r_[periodic.shape[0] - 1, idx[:-1]]
    jumps = idx != prev + 1
    assert jumps.sum() >= 5  # it does jump (at the least from the final frame) ...
    assert np.all((idx - prev - 1) % 10 == 0)  # ... but only to frames of the same phase
    assert len(np.unique(idx)) == periodic.shape[0]


def test_video_texture_outputs_source_frames(periodic):
    p = VideoTexturePredictor(seed=5).fit(periodic)
    out = p.forecast(200, start=7)
    idx = p.indices(200, start=7)
    np.testing.assert_array_equal(out, periodic[idx])
    for row in out:
        assert np.any(np.all(periodic == row, axis=1))


def test_video_texture_prefers_natural_successor(clip):
    p = VideoTexturePredictor().fit(clip)
    P = p.transition_matrix
    t = clip.shape[0]
    assert all(np.argmax(P[i]) == i + 1 for i in range(t // 2))


def test_video_texture_future_cost_avoids_the_end(rng):
    # a circle traced twice with a drift: the end of the clip has only poor exits
    t = np.arange(60)
    x = np.column_stack([np.cos(2 * np.pi * t / 20), np.sin(2 * np.pi * t / 20), 0.02 * t])
    x = x @ rng.standard_normal((3, 16))
    with_fc = VideoTexturePredictor(avoid_dead_ends=True).fit(x)
    without = VideoTexturePredictor(avoid_dead_ends=False).fit(x)
    assert np.all(np.diff(with_fc.future_costs[20:]) > 0)
    np.testing.assert_array_equal(without.future_costs, 0.0)
    into_end = lambda p: p.transition_matrix[:40, 55:].sum()  # noqa: E731
    assert into_end(with_fc) < 0.1 * into_end(without)


def test_video_texture_sigma_is_fraction_of_mean_cost(periodic):
    a = VideoTexturePredictor(sigma_scale=0.05, avoid_dead_ends=False).fit(periodic)
    b = VideoTexturePredictor(sigma_scale=0.5, avoid_dead_ends=False).fit(periodic)
    assert b.sigma == pytest.approx(10 * a.sigma)
    c = a.transition_costs
    finite = c[np.isfinite(c)]
    assert a.sigma == pytest.approx(0.05 * finite[finite > 0].mean())
    # a larger sigma spreads the probability onto dissimilar frames
    off_phase = lambda p: p.transition_matrix[0, [j for j in range(50) if j % 10 != 1]].sum()  # noqa: E731
    assert off_phase(b) > off_phase(a)
