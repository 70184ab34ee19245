"""chaosynth.metrics.agreement on cases whose answer is known by construction (pixel errors)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from chaosynth import metrics as M
from chaosynth.errors import ParameterError
from chaosynth.jsonsafe import jsonable
from signals import ar_texture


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
