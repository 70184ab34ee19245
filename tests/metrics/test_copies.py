"""chaosynth.metrics.copies on cases whose answer is known by construction (near copies)."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth import metrics as M
from signals import ar_texture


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
