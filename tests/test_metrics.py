"""chaosynth.metrics on cases whose answer is known by construction."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from chaosynth import metrics as M
from chaosynth.errors import ParameterError
from chaosynth.jsonsafe import jsonable


def ar_texture(rng, t=60, h=24, w=32, c=None, phi=0.9, mean=128.0, sd=25.0):
    """Stationary AR(1) video in time: consecutive frames correlated, far ones not."""
    shape = (h, w) if c is None else (h, w, c)
    x = np.empty((t,) + shape)
    x[0] = rng.standard_normal(shape)
    for i in range(1, t):
        x[i] = phi * x[i - 1] + math.sqrt(1 - phi**2) * rng.standard_normal(shape)
    return mean + sd * x


def rolling_pattern(t=40, h=16, w=64, speed=1):
    """A smooth periodic pattern translated by whole pixels: every jump is identical."""
    x = np.arange(w)
    row = 128 + 50 * np.sin(2 * np.pi * x / w) + 20 * np.cos(2 * np.pi * 3 * x / w)
    img = np.repeat(np.rint(row)[None, :], h, axis=0).astype(np.uint8)
    return np.stack([np.roll(img, speed * i, axis=1) for i in range(t)])


# --------------------------------------------------------------------------- std ratio, drift, saturation


def test_frozen_video_has_zero_temporal_std(rng):
    src = ar_texture(rng)
    frozen = np.repeat(src[:1], 40, axis=0)
    assert M.temporal_sigma(frozen) == 0.0
    ratios = M.windowed_std_ratio(src, frozen, 10)
    assert ratios.shape == (4,)
    assert np.all(ratios == 0.0)


def test_std_ratio_of_source_and_scaled_copy(rng):
    src = ar_texture(rng, t=60)
    same = M.windowed_std_ratio(src, src, 20)
    assert same.shape == (3,)
    assert same.mean() == pytest.approx(1.0, rel=1e-12)
    half = 128 + 0.5 * (src - 128)
    assert M.windowed_std_ratio(src, half, 20).mean() == pytest.approx(0.5, rel=1e-12)
    # trailing partial window ignored
    assert M.windowed_std_ratio(src, src[:45], 20).shape == (2,)


def test_std_ratio_colour_and_uint8(rng):
    src = np.clip(ar_texture(rng, c=3), 0, 255).astype(np.uint8)
    assert M.windowed_std_ratio(src, src, 30).mean() == pytest.approx(1.0)


def test_mean_drift_known_offset(rng):
    src = ar_texture(rng, t=40)
    sigma = M.temporal_sigma(src)
    drift = M.windowed_mean_drift(src, src + 0.3 * sigma, 40)
    assert drift.shape == (1,)
    assert drift[0] == pytest.approx(0.3, rel=1e-9)
    assert M.windowed_mean_drift(src, src, 40)[0] == pytest.approx(0.0, abs=1e-9)
    frozen = np.full((10, 4, 4), 7.0)
    assert M.windowed_mean_drift(frozen, frozen, 5).tolist() == [0.0, 0.0]


def test_saturation_excess():
    src = np.full((4, 8, 8), 100, np.uint8)
    src[0, 0, :2] = (0, 255)  # the source's own share: 2 / 256
    assert M.saturation_excess(src, src) == 0.0
    out = src.astype(np.float64).copy()
    out[:, :4] = 255.0  # half the values
    out[0, 0, :2] = (0.2, 254.7)  # float values rounding to 0 / 255 count
    assert M.saturation_excess(src, out) == pytest.approx(0.5 - 2 / 256)


# --------------------------------------------------------------------------- seams


def test_grid_borders():
    assert M.grid_borders(64, 16) == [16, 32, 48]
    assert M.grid_borders(64, 32, 16) == [24, 40, 56]  # middle of each overlap
    assert M.grid_borders(64, 20, offset=5) == [5, 25, 45]
    assert M.grid_borders(70, 25) == [25, 50]


def test_seam_ratio_smooth_image_is_one():
    h, w = 40, 50
    yy, xx = np.mgrid[0:h, 0:w]
    ramp = np.repeat((xx + yy)[None].astype(float), 3, axis=0)
    assert M.seam_ratio(ramp, 10) == pytest.approx(1.0, abs=1e-12)
    wavy = ramp + 3 * np.sin(xx / 7.0) * np.cos(yy / 5.0)
    assert M.seam_ratio(wavy, xs=[10, 20, 30, 40], ys=[10, 20, 30]) == pytest.approx(1.0, abs=0.1)


def test_seam_ratio_shows_an_artificial_grid(rng):
    tex = ar_texture(rng, t=6, h=48, w=48, sd=10)
    assert M.seam_ratio(tex, 16) == pytest.approx(1.0, abs=0.1)
    # +30 on every other tile: steps exactly at the tile borders
    yy, xx = np.mgrid[0:48, 0:48]
    checker = 30.0 * (((yy // 16) + (xx // 16)) % 2)
    tiled = tex + checker
    assert M.seam_ratio(tiled, 16) > 2.0
    assert M.seam_ratio(tiled, 16) == pytest.approx(M.seam_ratio(tiled, xs=[16, 32], ys=[16, 32]))
    # +30 on the border lines themselves
    lined = tex.copy()
    lined[:, :, [16, 32]] += 30
    lined[:, [16, 32], :] += 30
    assert M.seam_ratio(lined, xs=[16, 32], ys=[16, 32]) > 1.5
    change = M.seam_ratio_change(tex, tiled, [16, 32], [16, 32])
    assert change > 1.0
    assert M.seam_ratio_change(tex, tex, [16, 32], [16, 32]) == pytest.approx(0.0, abs=1e-12)


def test_seam_ratio_arguments(rng):
    v = ar_texture(rng, t=2, h=20, w=20)
    with pytest.raises(ParameterError, match="xs"):
        M.seam_ratio(v, xs=[0, 5])
    with pytest.raises(ParameterError, match="patch"):
        M.seam_ratio(v)
    with pytest.raises(ParameterError, match="no border"):
        M.seam_ratio(v, 40)


# --------------------------------------------------------------------------- jumps


def test_loop_has_one_jump_per_repetition():
    src = rolling_pattern(t=40)
    jumps = M.frame_jumps(src)
    assert jumps.shape == (39,)
    assert np.all(jumps == jumps[0])  # uniform by construction
    looped = np.concatenate([src] * 3)
    res = M.jump_excess(src, looped)
    assert res["count"] == 2
    assert res["indices"] == [39, 79]
    assert res["count_above_max"] == 2
    assert res["max_ratio"] > 5
    assert M.jump_excess(src, src)["count"] == 0


def test_frame_jumps_known_values():
    v = np.zeros((4, 3, 3))
    v[1] += 2
    v[2] += 2
    v[3] -= 1
    assert M.frame_jumps(v).tolist() == [2.0, 0.0, 3.0]


# --------------------------------------------------------------------------- near copies


def test_copy_of_source_is_all_near_copies(rng):
    src = ar_texture(rng, t=30)
    res = M.near_copies(src, src)
    assert res["fraction"] == 1.0
    assert res["longest_run"] == 30
    assert res["nearest"].tolist() == list(range(30))
    assert np.all(res["mse"] == 0)
    assert res["threshold"] > 0


def test_near_copy_runs_and_non_copies(rng):
    src = ar_texture(rng, t=30)
    rev = M.near_copies(src, src[::-1])
    assert rev["fraction"] == 1.0 and rev["longest_run"] == 1
    mixed = np.concatenate([src[5:15], src[20:24], src[2:3]])
    assert M.near_copies(src, mixed)["longest_run"] == 10
    fresh = ar_texture(rng, t=10)  # same statistics, new frames
    res = M.near_copies(src, fresh)
    assert res["fraction"] == 0.0 and res["longest_run"] == 0
    # explicit threshold
    noisy = src[:5] + rng.standard_normal(src[:5].shape)  # MSE ~ 1
    assert M.near_copies(src, noisy, threshold=2.0)["fraction"] == 1.0
    assert M.near_copies(src, noisy, threshold=0.5)["fraction"] == 0.0


def test_near_copies_on_large_frames_use_exact_reranking(rng):
    src = ar_texture(rng, t=12, h=90, w=100, c=3)  # 27,000 values: coarse search
    synth = np.concatenate([src[4:9], src[[2]] + 0.5])
    res = M.near_copies(src, synth)
    assert res["nearest"].tolist() == [4, 5, 6, 7, 8, 2]
    assert res["mse"][:5].tolist() == [0.0] * 5
    assert res["mse"][5] == pytest.approx(0.25)
    assert res["longest_run"] == 5 and res["fraction"] == 1.0


def test_near_copies_of_repeated_frames_flags_exact_copies():
    src = np.repeat(np.arange(5, dtype=float)[:, None, None] * 10, 2, axis=0) * np.ones((1, 4, 4))
    res = M.near_copies(src, src)  # nearest other frame is a duplicate: threshold 0
    assert res["threshold"] == 0.0
    assert res["fraction"] == 1.0


def test_near_copies_large_values_precision(rng):
    # uncentred float32 Gram products would misorder these; float64 + centring must not
    base = rng.integers(0, 256, size=(6, 40, 40, 3)).astype(np.uint8)
    synth = base[[3, 1]].astype(np.float64) + 0.01
    res = M.near_copies(base, synth)
    assert res["nearest"].tolist() == [3, 1]
    assert res["mse"] == pytest.approx([1e-4, 1e-4])


# --------------------------------------------------------------------------- pixel errors


def test_mse_psnr_of_shifted_copy(rng):
    a = rng.integers(20, 200, size=(5, 16, 16, 3)).astype(np.uint8)
    b = a.astype(np.float64) + 10
    assert M.mse(a, b) == pytest.approx(100.0)
    assert M.psnr(a, b) == pytest.approx(10 * math.log10(255**2 / 100))
    assert M.psnr(a, a) == math.inf
    assert M.ssim(a, a) == pytest.approx(1.0)
    assert 0 < M.ssim(a, b) < 1.0
    with pytest.raises(ParameterError, match="shape"):
        M.mse(a, b[:4])


def test_ssim_grey_and_small_frames(rng):
    a = rng.uniform(0, 255, size=(3, 12, 12))
    assert M.ssim(a, a) == pytest.approx(1.0)
    with pytest.raises(ParameterError, match="7x7"):
        M.ssim(a[:, :5, :5], a[:, :5, :5])


def test_horizon_errors(rng):
    truth = ar_texture(rng, t=8, h=16, w=16)
    pred = truth + np.arange(8)[:, None, None]  # error grows: frame k is off by k
    res = M.horizon_errors(truth, pred)
    assert sorted(res, key=str) == [1, 5, "all"]  # 10 and 25 exceed T
    assert res[1]["mse"] == 0.0 and res[1]["psnr"] == math.inf and res[1]["ssim"] == pytest.approx(1.0)
    assert res[5]["mse"] == pytest.approx(np.mean(np.arange(5) ** 2))
    assert res["all"]["mse"] == pytest.approx(np.mean(np.arange(8) ** 2))
    mean_frame = np.broadcast_to(truth.mean(axis=0), truth.shape)
    assert M.horizon_errors(truth, mean_frame, ("all",), with_ssim=False)["all"]["nrmse"] == pytest.approx(1.0)
    json.dumps(jsonable(res), allow_nan=False)


def test_per_frame_errors_agree_with_horizons_and_valid_time(rng):
    truth = ar_texture(rng, t=8, h=16, w=16)
    pred = truth + np.arange(8)[:, None, None]
    per = M.per_frame_errors(truth, pred)
    assert per["mse"] == pytest.approx(np.arange(8) ** 2)
    assert per["psnr"][0] == math.inf and per["psnr"][2] == pytest.approx(10 * math.log10(255**2 / 4))
    assert per["ssim"][0] == pytest.approx(1.0) and per["ssim"][7] < 1.0
    res = M.horizon_errors(truth, pred)
    assert per["mse"][:5].mean() == pytest.approx(res[5]["mse"])
    assert per["ssim"].mean() == pytest.approx(res["all"]["ssim"])
    # the first frame whose nrmse exceeds 0.5 is the valid prediction time
    first_bad = int(np.flatnonzero(per["nrmse"] > 0.5)[0])
    assert M.valid_prediction_time(truth, pred) == first_bad
    series = rng.standard_normal((6, 3))
    assert set(M.per_frame_errors(series, series, with_ssim=False)) == {"mse", "psnr", "nrmse"}


def test_valid_prediction_time(rng):
    truth = ar_texture(rng, t=20, h=10, w=10)
    assert M.valid_prediction_time(truth, truth) == 20
    pred = truth.copy()
    pred[7:] += 3 * M._truth_sigma(truth)
    assert M.valid_prediction_time(truth, pred) == 7
    mean_frame = np.broadcast_to(truth.mean(axis=0), truth.shape)
    assert M.valid_prediction_time(truth, mean_frame, threshold=0.5) == 0
    assert M.valid_prediction_time(truth, mean_frame, threshold=2.0) == 20
    # works on plain (T, D) series too (motion capture)
    series = rng.standard_normal((15, 4))
    assert M.valid_prediction_time(series, series) == 15


# --------------------------------------------------------------------------- distributions


def test_spectrum_distance(rng):
    a = ar_texture(rng, t=64, h=12, w=12)
    assert M.spectrum_distance(a, a) == 0.0
    same_process = ar_texture(rng, t=96, h=12, w=12)  # different length, same spectrum
    white = ar_texture(rng, t=64, h=12, w=12, phi=0.0)
    near = M.spectrum_distance(a, same_process)
    far = M.spectrum_distance(a, white)
    assert near < 0.25 * far
    assert M.self_reference(a, M.spectrum_distance) < 0.25 * far
    frozen = np.repeat(a[:1], 20, axis=0)
    assert M.spectrum_distance(frozen, frozen) == 0.0


def test_histogram_distance(rng):
    a = rng.integers(20, 200, size=(4, 16, 16, 3)).astype(np.uint8)
    assert M.histogram_distance(a, a) == 0.0
    assert M.histogram_distance(a, a.astype(float) + 10) == pytest.approx(10.0)
    assert M.histogram_distance(a, a[::-1, ::-1]) == pytest.approx(0.0)  # order does not matter
    with pytest.raises(ParameterError, match="channels"):
        M.histogram_distance(a, a[..., 0])


def test_self_reference_uses_halves():
    v = np.concatenate([np.zeros((3, 4, 4)), np.full((3, 4, 4), 5.0)])
    assert M.self_reference(v, M.histogram_distance) == pytest.approx(5.0)


# --------------------------------------------------------------------------- report


def test_texture_report_of_a_replay(rng):
    src = np.clip(ar_texture(rng, t=40, h=24, w=24), 0, 255)
    full = np.concatenate([src, src])
    rep = M.texture_report(src, full, n_source=40, patch_borders=([8, 16], [8, 16]))
    text = json.dumps(rep, allow_nan=False)
    assert json.loads(text) == rep
    assert rep["n_source"] == 40 and rep["n_synth"] == 40 and rep["window"] == 20
    assert rep["near_copy_fraction"] == 1.0 and rep["near_copy_longest_run"] == 40
    # the loop point (last source frame -> first) plus the replay of the source's
    # own largest jump (its top 1% of 39 jumps): 2 above the 99th percentile ...
    assert rep["jump_count"] == 2
    assert rep["jump_expected_count"] == pytest.approx(0.4)
    # ... and only the loop point above the source's largest jump
    assert rep["jump_count_above_max"] == 1
    assert rep["std_ratio_min"] == pytest.approx(min(M.windowed_std_ratio(src, src, 20)))
    assert rep["mean_drift_max"] == pytest.approx(max(M.windowed_mean_drift(src, src, 20)))
    assert rep["histogram_distance"] == 0.0 and rep["histogram_ratio"] == 0.0
    assert rep["spectrum_distance"] == 0.0
    assert rep["saturation_excess"] == 0.0
    assert rep["seam_ratio_change"] == pytest.approx(0.0)


def test_texture_report_of_a_fade(rng):
    src = ar_texture(rng, t=40, h=16, w=16)
    fade = np.broadcast_to(src.mean(axis=0), (60, 16, 16))
    rep = M.texture_report(src, np.concatenate([src, fade]), n_source=40, patch_borders={"patch": 8})
    assert rep["std_ratio_max"] == 0.0
    assert rep["near_copy_fraction"] == 0.0
    assert rep["spectrum_ratio"] > 1.0
    assert "seam_ratio_synth" in rep


def test_texture_report_arguments(rng):
    src = ar_texture(rng, t=10, h=8, w=8)
    with pytest.raises(ParameterError, match="n_source"):
        M.texture_report(src, src, n_source=10)
    with pytest.raises(ParameterError, match="frame shape"):
        M.texture_report(src, src[:, :4], n_source=5)
    with pytest.raises(ParameterError, match="patch_borders"):
        M.texture_report(src, np.concatenate([src, src]), n_source=10, patch_borders=5)
    bad = src.copy()
    bad[3, 2, 2] = np.nan
    with pytest.raises(ParameterError, match="NaN"):
        M.windowed_std_ratio(src, bad, 5)
    with pytest.raises(ParameterError, match="window"):
        M.windowed_std_ratio(src, src, 11)
