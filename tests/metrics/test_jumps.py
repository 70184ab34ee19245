"""chaosynth.metrics.jumps on cases whose answer is known by construction (jumps)."""

from __future__ import annotations

import numpy as np

from chaosynth import metrics as M


def rolling_pattern(t=40, h=16, w=64, speed=1):
    """A smooth periodic pattern translated by whole pixels: every jump is identical."""
    x = np.arange(w)
    row = 128 + 50 * np.sin(2 * np.pi * x / w) + 20 * np.cos(2 * np.pi * 3 * x / w)
    img = np.repeat(np.rint(row)[None, :], h, axis=0).astype(np.uint8)
    return np.stack([np.roll(img, speed * i, axis=1) for i in range(t)])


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
