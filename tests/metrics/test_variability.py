"""chaosynth.metrics.variability on cases whose answer is known by construction (std ratio, drift, saturation)."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth import metrics as M
from signals import ar_texture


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
