"""Mocap synthesis pipeline and quality figures: long synthesis of the bundled walk, held-out accuracy,
joint positions, contact keeping, drift levelling, and the kernel's no-stall memory."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.mocap.motion import clamp_to_limits
from chaosynth.mocap.pipeline import (
    MOCAP_PARAMS,
    decode_positions,
    encode_positions,
    keep_contacts,
    level_series,
    loop_window,
    synthesize_motion,
    synthesize_positions,
)
from chaosynth.mocap.quality import held_out_errors, long_synthesis_report, stride_period
from chaosynth.mocap.skeleton import forward_kinematics, joint_names
from chaosynth.predict import make_predictor


@pytest.fixture(scope="module")
def long07(skel07, walk07):
    """The bundled 316-frame walk extended to 3x its length with the default settings."""
    out, stats = synthesize_motion(walk07, 3 * walk07.n_frames)
    return out, stats


@pytest.fixture(scope="module")
def report07(skel07, walk07):
    """``--limits asf``: every frame, the recording included, clamped to the ASF limits."""
    from chaosynth.mocap.pipeline import MOCAP_DETREND

    out, _ = synthesize_motion(walk07, 3 * walk07.n_frames, limits="asf")
    return long_synthesis_report(skel07, walk07.values, out, fps=walk07.fps, detrend=MOCAP_DETREND, clamped=True)


def test_output_starts_with_the_input_and_has_the_length(walk07, long07):
    out, stats = long07
    t = walk07.n_frames
    assert out.shape == (3 * t, walk07.values.shape[1])
    assert stats["frames_synthesised"] == 2 * t and stats["start"] == t - 1
    # Default limits ("observed"): the copied frames are the recording, bit for bit.
    assert stats["limits"] == "observed" and np.array_equal(out[:t], walk07.values)


def test_asf_limits_clamp_the_recording_too(walk07):
    out, stats = synthesize_motion(walk07, 400, limits="asf")
    t = walk07.n_frames
    # The recording exceeds its ASF limits at the wrists, thumbs, neck and hips; those values are
    # clamped, the channels that respect their limits are untouched.
    same = np.all(np.isclose(out[:t], clamp_to_limits(walk07.skeleton, walk07.values)), axis=0)
    assert same.sum() >= 50 and stats["input_values_clamped"] > 100
    assert not np.array_equal(out[:t], walk07.values)
    assert stats["channels_embedded"] + len(stats["channels_carried"]) == stats["series_channels"] + len(
        stats["channels_carried"]
    )
    assert stats["channels_carried"] and stats["lag"]["min"] >= 1 and stats["dim"]["max"] >= 1


def test_long_synthesis_of_the_bundled_walk(report07):
    """``--limits asf`` (ASF limits enforced on every frame, root shifted to keep planted feet)."""
    r = report07
    assert r["passed"]["limits"], r["limit_violation"]
    assert r["passed"]["bone_lengths"], r["bone_length_range_mm"]
    assert r["gait_period_worst_rel"] <= 0.05
    assert r["forward_speed_worst_rel"] <= 0.10
    assert r["skating_synth"] <= 1.5 * r["skating_source"]
    # Clamping costs: the recording's own knee snap at frame 261 moves the toes 8.4 cm in a frame
    # once its over-extended hip is clamped, and keeping the feet planted makes the root sway.
    assert r["jump_synth_cm"] <= 1.4 * r["jump_source_cm"]
    assert r["std_ratio_min"] >= 0.75 and r["std_ratio_fail_fraction"] <= 0.05


def test_long_synthesis_with_observed_limits(skel07, walk07):
    """The model's own quality: input verbatim, continuation within the ASF limits widened to the input's range."""
    from chaosynth.mocap.pipeline import MOCAP_DETREND, observed_limits

    out, _ = synthesize_motion(walk07, 3 * walk07.n_frames, limits="observed")
    r = long_synthesis_report(skel07, walk07.values, out, fps=walk07.fps, detrend=MOCAP_DETREND)
    from chaosynth.mocap.pipeline import clamp_to

    lim = observed_limits(skel07, walk07.values)
    free = np.tile([-np.inf, np.inf], (len(lim), 1))
    wrapped = clamp_to(skel07, out[316:], free)  # wrapped as the clamp sees them, not clipped
    assert np.all(wrapped >= lim[:, 0] - 1e-9) and np.all(wrapped <= lim[:, 1] + 1e-9)
    assert np.array_equal(out[:316], walk07.values)
    p = r["passed"]
    assert p["bone_lengths"] and p["gait_period"] and p["forward_speed"] and p["jump"] and p["skating"]
    assert r["skating_synth"] <= 1.0 * r["skating_source"]  # measured 0.83 (feet planted)
    assert r["channel_jump_ratio"] <= 1.0 + 1e-9  # seams blended
    assert 0.75 <= r["std_ratio_min"] and r["std_ratio_max"] <= 1.2 and r["std_ratio_fail_fraction"] <= 0.02


def test_walker_keeps_walking_forward(skel07, walk07, long07):
    pos = forward_kinematics(skel07, long07[0])
    t = walk07.n_frames
    root = pos[:, 0, [0, 2]]
    step = root[2 * t] - root[t]  # one source length of synthesis
    src = root[t - 1] - root[0]
    assert np.linalg.norm(step) > 0.85 * np.linalg.norm(src)
    cos = step @ src / (np.linalg.norm(step) * np.linalg.norm(src))
    assert cos > 0.5  # still heading roughly the same way


def test_deterministic(walk07):
    a, _ = synthesize_motion(walk07, 400)
    b, _ = synthesize_motion(walk07, 400)
    assert np.array_equal(a, b)


def test_start_and_lengths(walk07):
    out, stats = synthesize_motion(walk07, 250, start=200)
    assert out.shape[0] == 250 and stats["start"] == 200
    with pytest.raises(ParameterError, match="n_total"):
        synthesize_motion(walk07, 150, start=200)
    with pytest.raises(ParameterError, match="start"):
        synthesize_motion(walk07, 500, start=316)
    with pytest.raises(ParameterError, match="at least"):
        synthesize_motion(walk07.values[:10], 50, skeleton=walk07.skeleton)
    with pytest.raises(ParameterError, match="skeleton"):
        synthesize_motion(walk07.values, 500)


def test_other_limit_modes_keep_the_input_verbatim(skel07, walk07):
    from chaosynth.mocap.pipeline import observed_limits
    from chaosynth.mocap.quality import limit_violation

    for mode in ("none", "observed"):
        out, stats = synthesize_motion(walk07, 400, limits=mode)
        assert np.array_equal(out[: walk07.n_frames], walk07.values) and stats["limits"] == mode
    lim = observed_limits(skel07, walk07.values)
    asf = skel07.channel_limits()
    assert np.all(lim[:, 0] <= asf[:, 0]) and np.all(lim[:, 1] >= asf[:, 1])
    assert limit_violation(skel07, walk07.values) > 20  # the recording exceeds its ASF limits
    with pytest.raises(ParameterError, match="limits"):
        synthesize_motion(walk07, 400, limits="loose")


def test_univariate_and_baselines_run(walk07):
    from dataclasses import replace

    out, stats = synthesize_motion(walk07, 360, params=replace(MOCAP_PARAMS, univariate=True))
    assert out.shape[0] == 360 and stats["univariate"] and np.all(np.isfinite(out))
    out, stats = synthesize_motion(walk07, 360, params=replace(MOCAP_PARAMS, method="last"))
    assert np.all(np.isfinite(out))


def test_held_out_multivariate_beats_zero_velocity(skel07, walk07):
    from chaosynth.evaluation.protocol import DEFAULT_TRAIN_FRACTION, split_point

    h = held_out_errors(skel07, walk07.values, params=MOCAP_PARAMS, fps=walk07.fps)
    # the split of ``chaosynth evaluate`` (one held-out rule): round(0.67 * 316) = 212
    assert h["train_frames"] == split_point(316, DEFAULT_TRAIN_FRACTION) == 212
    assert h["horizon_frames"] == [30, 60, 120]
    m, z = h["methods"]["multivariate"], h["methods"]["zero-velocity"]
    for key in ("angle_deg", "position_cm"):
        assert m[key][1] < z[key][1]  # 0.5 s
    assert np.isnan(m["angle_deg"][2])  # 1 s is beyond the held-out third of a 316-frame trial


def test_keep_contacts_reduces_clamping_skate(skel07, walk07):
    from chaosynth.mocap.gait import foot_skating

    names = joint_names(skel07)
    raw = walk07.values
    cl = clamp_to_limits(skel07, raw)
    kept, shift = keep_contacts(skel07, raw, cl)
    sk = [foot_skating(forward_kinematics(skel07, v), names, 120.0) for v in (raw, cl, kept)]
    assert sk[2] < 0.7 * sk[1] and 0 < shift < 0.2
    # only the root translation changes
    n_root = len(skel07.root_order)
    assert np.array_equal(kept[:, n_root:], cl[:, n_root:])


def test_level_series_keeps_the_anchor_value():
    t = np.arange(100.0)
    x = np.column_stack([np.sin(t / 5), 0.1 * t + np.sin(t / 7)])
    out, names = level_series(x, ["a", "b"], 60, 1.5)
    assert names == ["b"] and np.array_equal(out[:, 0], x[:, 0])
    assert out[60, 1] == x[60, 1] and abs(np.polyfit(t, out[:, 1], 1)[0]) < 0.01
    out, names = level_series(x, ["a", "b"], 99, ("a",))
    assert names == ["a"]
    assert level_series(x, ["a", "b"], 0, None)[1] == []


def test_loop_window():
    assert loop_window(128.0, 300) == 192  # two periods fit: loops go back two
    assert loop_window(128.0, 200) == 64
    assert loop_window(128.0, 100) is None
    assert loop_window(float("nan"), 300) is None


def test_stride_period_ignores_exact_multiples(rng):
    t = np.arange(600)
    stride = 100
    h = np.sin(2 * np.pi * t / stride) + 0.3 * np.sin(2 * np.pi * t / (2 * stride))  # a 2-stride loop
    assert abs(stride_period(h, 100.0) - 1.0) < 0.03


def test_kernel_stall_memory_makes_loops_longer():
    """With a no-stall window longer than a period, remembering several past dominant rows keeps the
    state from flipping back after a jump, so it loops through two periods of a drifting channel."""
    t = np.arange(130.0)
    s = np.stack([np.sin(2 * np.pi * t / 40), np.cos(2 * np.pi * t / 40), 0.004 * t], 1)
    ranges = {}
    for mem in (1, 8):
        p = make_predictor("kernel", standardize="global", lags=1, dims=3, neighbours=2, pull=0.9,
                           stall_window=60, stall_memory=mem).fit(s)  # fmt: skip
        f = p.forecast(400)
        ranges[mem] = np.ptp(f[100:, 2])
        assert np.ptp(f[100:, 0]) > 1.9  # the oscillation keeps its amplitude
    assert ranges[1] < 0.1 < 0.13 < ranges[8]
    with pytest.raises(ParameterError, match="stall_memory"):
        make_predictor("kernel", stall_memory=0)


# ---------------------------------------------------------------------------- positions
def test_positions_round_trip(walk07_positions):
    p = walk07_positions[:50]
    s = encode_positions(p, 0)
    back = decode_positions(s, 0, p[0, 0])
    np.testing.assert_allclose(back, p, atol=1e-12)


def test_synthesize_positions_continues_the_walk(walk07_positions):
    p = walk07_positions
    out, stats = synthesize_positions(p, 2 * len(p), reference=0)
    assert out.shape == (2 * len(p),) + p.shape[1:]
    assert np.array_equal(out[: len(p)], p)
    new = out[len(p) :]
    rel = new - new[:, :1]
    rel_src = p - p[:, :1]
    ratio = rel.reshape(len(new), -1).std(0) / np.maximum(rel_src.reshape(len(p), -1).std(0), 1e-9)
    assert np.median(ratio) > 0.8
    jump = np.linalg.norm(np.diff(out[len(p) - 1 :], axis=0), axis=-1).max()
    assert jump <= 1.2 * np.linalg.norm(np.diff(p, axis=0), axis=-1).max()
    # the reference joint keeps travelling
    assert np.linalg.norm(new[-1, 0, [0, 2]] - new[0, 0, [0, 2]]) > 2.0
    with pytest.raises(ParameterError, match="reference"):
        synthesize_positions(p, 400, reference=99)


@pytest.mark.slow
@pytest.mark.parametrize("trial", ["02_01", "07_01", "07_02", "07_09"])
def test_every_shared_walk_meets_the_long_synthesis_targets(shared_data, trial):
    """Default settings at 3x: skating <= 1.2x, jumps <= the recording's, std in band, period 2%, speed 3%."""
    from chaosynth.mocap.amc import read_amc
    from chaosynth.mocap.asf import read_asf
    from chaosynth.mocap.pipeline import MOCAP_DETREND, observed_limits

    src = shared_data / "cmu-mocap-asf-amc"
    skel = read_asf(src / f"{trial[:2]}.asf")
    walk = read_amc(src / f"{trial}.amc", skel)
    out, stats = synthesize_motion(walk, 3 * walk.n_frames)
    assert np.array_equal(out[: walk.n_frames], walk.values)
    r = long_synthesis_report(skel, walk.values, out, fps=walk.fps, detrend=MOCAP_DETREND,
                              limits=observed_limits(skel, walk.values))  # fmt: skip
    failed = [k for k, ok in r["passed"].items() if not ok]
    assert not failed, (
        failed,
        {
            k: r[k]
            for k in (
                "skating_synth",
                "skating_source",
                "std_ratio_min",
                "std_ratio_fail_fraction",
                "channel_jump_ratio",
            )
        },
    )


def test_fit_series_applies_the_kernels_loop_rule():
    from chaosynth.mocap.pipeline import MOCAP_MODEL_OPTIONS, MOCAP_PARAMS, dominant_period, fit_series

    fps = 120.0
    t = np.arange(420) / fps
    x = np.column_stack([np.sin(2 * np.pi * t / 1.1 + k) + 0.2 * np.sin(4 * np.pi * t / 1.1) for k in range(4)])
    x = x + 0.01 * np.random.default_rng(1).standard_normal(x.shape)
    summ = fit_series(x, MOCAP_PARAMS, MOCAP_MODEL_OPTIONS, fps=fps).summary()
    period = dominant_period(x, fps)
    assert summ.loop_period == period and abs(period - 132) < 3
    assert (summ.no_stall, summ.stall_window, summ.stall_memory) == (
        True,
        loop_window(period, summ.attractor_rows),
        summ.layout.span + 1,
    )
    plain = fit_series(x, MOCAP_PARAMS, {"max_span_fraction": 0.03}, fps=fps).summary()
    assert plain.loop_period is None and plain.stall_window == MOCAP_PARAMS.build().stall_window
