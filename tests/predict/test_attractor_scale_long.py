"""attractor_scale on long series: memory in blocks, and the kd-tree path agrees with the brute force."""

import numpy as np

from chaosynth.predict import kernel as K


def _rows(n, rng):
    t = np.arange(n)
    return np.stack([np.sin(t * 0.05), np.cos(t * 0.05), np.sin(t * 0.37) + 0.01 * rng.normal(size=n)], 1)


def test_tree_path_matches_brute_force(rng, monkeypatch):
    rows = _rows(60_000, rng)
    tree = K.attractor_scale(rows, theiler=3)
    monkeypatch.setattr(K, "TREE_MIN_ROWS", 10**12)
    brute = K.attractor_scale(rows, theiler=3)
    assert abs(tree / brute - 1) < 1e-8


def test_blocked_brute_force_is_the_one_block_result(rng, monkeypatch):
    rows = _rows(3000, rng)
    whole = K.attractor_scale(rows, theiler=2)
    monkeypatch.setattr(K, "SCALE_BLOCK_BYTES", 8 * 3000 * 7)  # 7 queries per block
    assert K.attractor_scale(rows, theiler=2) == whole
