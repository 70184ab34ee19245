"""chaosynth.metrics.seams on cases whose answer is known by construction (seams)."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth import metrics as M
from chaosynth.errors import ParameterError
from signals import ar_texture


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
