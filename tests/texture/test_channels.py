"""The channel reductions give numpy's own bytes (the renderer's output must not change with them)."""

import numpy as np
import pytest

from chaosynth.texture.channels import channel_max, channel_mean, channel_sum


@pytest.mark.parametrize("channels", [1, 3])
@pytest.mark.parametrize("strided", [False, True])
def test_channel_reductions_match_numpy_bit_for_bit(channels, strided):
    rng = np.random.default_rng(channels)
    x = (rng.random((7, 40, 30, channels)) * 255).astype(np.float32) ** 2  # large values: rounding shows
    if strided:
        x = x[:, 3:31:2, ::3]
    assert np.array_equal(channel_sum(x), x.sum(axis=-1))
    assert np.array_equal(channel_mean(x), x.mean(axis=-1))
    assert np.array_equal(channel_max(x), x.max(axis=-1, keepdims=True))
    assert channel_sum(x).dtype == x.sum(axis=-1).dtype and channel_mean(x).dtype == np.float32


def test_channel_sum_adds_in_numpy_order():
    # 1 + 1e8 - 1e8 in float32 depends on the order: (x0 + x1) + x2 loses the 1
    x = np.array([[1.0, 1e8, -1e8]], np.float32)
    assert channel_sum(x)[0] == x.sum(axis=-1)[0] == np.float32(0.0)
