"""chaosynth.periodicity (the autocorrelation period search) and chaosynth.pixels (round and clip)."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.periodicity import autocorrelation, autocorrelation_period
from chaosynth.pixels import to_uint8


@pytest.mark.parametrize("period", [0.45, 0.8, 1.07, 2.3])
def test_period_of_a_sine_with_noise(period):
    rng = np.random.default_rng(1)
    t = np.arange(1200) / 120.0
    x = np.sin(2 * np.pi * t / period) + 0.1 * rng.normal(size=t.size)
    assert autocorrelation_period(x, 120.0) == pytest.approx(period, rel=0.01)


def test_columns_are_averaged_and_constant_columns_ignored():
    t = np.arange(900) / 100.0
    x = np.stack([np.sin(2 * np.pi * t / 0.9), np.full(t.size, 3.0), np.sin(2 * np.pi * t / 0.9 + 1.0)], axis=1)
    assert autocorrelation_period(x, 100.0) == pytest.approx(0.9, rel=0.01)
    assert autocorrelation(np.ones((50, 2))) is None
    assert np.isnan(autocorrelation_period(np.ones(50), 100.0))


def test_relative_takes_the_fundamental_not_a_stronger_multiple():
    # a two-stride loop repeated exactly: the 2-stride lag correlates best, the stride lag nearly as well
    rng = np.random.default_rng(0)
    phase = np.arange(60) / 60
    loop = np.concatenate([np.sin(2 * np.pi * phase), np.sin(2 * np.pi * phase) + 0.5 * np.sin(4 * np.pi * phase)])
    loop = loop + 0.05 * rng.normal(size=loop.size)
    x = np.tile(loop, 8)
    fps = 60.0
    highest = autocorrelation_period(x, fps, max_period=2.5)
    first = autocorrelation_period(x, fps, max_period=2.5, relative=0.85)
    assert highest == pytest.approx(2.0, abs=0.02)
    assert first == pytest.approx(1.0, abs=0.02)


def test_no_peak_in_range_is_nan_and_bad_input_is_refused():
    x = np.sin(2 * np.pi * np.arange(400) / 300.0)  # period 3 s at 100 fps, searched only up to 1 s
    assert np.isnan(autocorrelation_period(x, 100.0, max_period=1.0))
    with pytest.raises(ParameterError, match="height_signal"):
        autocorrelation_period(np.array([1.0, np.nan, 2.0, 3.0, 4.0]), 100.0, name="height_signal")
    with pytest.raises(ParameterError, match="min_period"):
        autocorrelation_period(x, 100.0, min_period=2.0, max_period=1.0)
    with pytest.raises(ParameterError, match="fps"):
        autocorrelation_period(x, 0.0)


def test_gait_and_stride_period_are_the_shared_search():
    from chaosynth.mocap.gait import gait_period
    from chaosynth.mocap.quality import stride_period

    rng = np.random.default_rng(2)
    x = np.sin(2 * np.pi * np.arange(700) / 130.0)[:, None] + 0.2 * rng.normal(size=(700, 2))
    assert gait_period(x, 120.0) == autocorrelation_period(x, 120.0)
    assert stride_period(x, 120.0) == autocorrelation_period(x, 120.0, relative=0.85)


def test_to_uint8_rounds_half_to_even_and_clips():
    x = np.array([[-0.6, -0.4, 0.5, 1.5], [2.5, 254.5, 255.4, 1e9]])
    out = to_uint8(x)
    assert out.dtype == np.uint8 and out.shape == x.shape
    assert out.tolist() == [[0, 0, 0, 2], [2, 254, 255, 255]]
    assert to_uint8(np.arange(256, dtype=np.uint8)).tolist() == list(range(256))
