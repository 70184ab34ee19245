"""chaosynth.metrics.report on cases whose answer is known by construction (report)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from chaosynth import metrics as M
from chaosynth.errors import ParameterError
from signals import ar_texture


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
