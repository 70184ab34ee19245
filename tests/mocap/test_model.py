"""chaosynth.mocap.model: frames check, model building and the stats read from summary()."""

from dataclasses import replace

import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.mocap.model import (
    LOOP_SECONDS,
    MIN_FRAMES,
    MOCAP_MODEL_OPTIONS,
    MOCAP_PARAMS,
    build_model,
    check_frames,
    fit_motion_model,
    loop_periods,
    model_stats,
)


def test_check_frames():
    assert check_frames(MIN_FRAMES, 100, None) == (100, MIN_FRAMES - 1)
    assert check_frames(200, 300, 50) == (300, 50)
    with pytest.raises(ParameterError, match="at least"):
        check_frames(MIN_FRAMES - 1, 100, None)
    with pytest.raises(ParameterError, match="start"):
        check_frames(200, 300, 200)
    with pytest.raises(ParameterError, match="n_total"):
        check_frames(200, 50, None)


def test_build_model_passes_the_kernel_options_and_the_loop_range():
    m = build_model(MOCAP_PARAMS, MOCAP_MODEL_OPTIONS, fps=60.0)
    assert m.loop is True and m.max_span_fraction == MOCAP_MODEL_OPTIONS["max_span_fraction"]
    assert m.loop_periods == loop_periods(60.0) == (LOOP_SECONDS[0] * 60.0, LOOP_SECONDS[1] * 60.0)
    assert build_model(MOCAP_PARAMS, {"loop": True, "loop_periods": (10.0, 20.0)}).loop_periods == (10.0, 20.0)
    lds = build_model(replace(MOCAP_PARAMS, method="lds"), MOCAP_MODEL_OPTIONS)  # kernel options ignored
    assert lds.name == "lds"


def test_model_stats_of_the_kernel_and_of_a_baseline(skel07, walk07):
    values = walk07.values[:300]
    enc, series, model, _ = fit_motion_model(skel07, values, model_options=MOCAP_MODEL_OPTIONS)
    stats = model_stats(model, enc.series_names)
    summ = model.summary()
    assert stats["method"] == "kernel" and stats["channels_embedded"] == int(summ.active.sum())
    assert stats["embedding_span"] == summ.layout.span and stats["attractor_rows"] == summ.attractor_rows
    assert (stats["no_stall_window"], stats["no_stall_memory"]) == (summ.stall_window, summ.stall_memory)
    assert stats["loop_period_frames"] == round(summ.loop_period, 2)
    assert [c["name"] for c in stats["per_channel"]] == [n for n, a in zip(enc.series_names, summ.active) if a]
    _, _, lds, _ = fit_motion_model(skel07, values, params=replace(MOCAP_PARAMS, method="lds"))
    assert model_stats(lds, enc.series_names) == {"method": "lds"}


def test_limits_observed_widen_the_asf_limits(skel07, walk07):
    from chaosynth.mocap.limits import clamp_to, observed_limits

    lim = observed_limits(skel07, walk07.values)
    asf = skel07.channel_limits()
    finite = np.all(np.isfinite(asf), axis=1)
    assert np.all(lim[finite, 0] <= asf[finite, 0]) and np.all(lim[finite, 1] >= asf[finite, 1])
    assert np.all(np.isinf(lim[~finite]))  # unlimited channels stay unlimited
    # the recording is within its own observed limits: clamping it changes no angle beyond wrapping
    again = clamp_to(skel07, walk07.values, lim)
    assert np.allclose(np.mod(again - walk07.values + 180.0, 360.0) - 180.0, 0.0, atol=1e-9)
