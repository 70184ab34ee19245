"""chaosynth.metrics.distributions on cases whose answer is known by construction (distributions)."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth import metrics as M
from chaosynth.errors import ParameterError
from signals import ar_texture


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
