"""Seam blending, spread matching and foot planting of a synthesised continuation."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.mocap.cleanup import blend_seams, match_spread, plant_feet
from chaosynth.mocap.gait import foot_skating, forward_speed
from chaosynth.mocap.skeleton import forward_kinematics, joint_names


def test_blend_removes_a_step_and_returns_to_the_path():
    t = np.arange(200.0)
    ref = np.sin(t / 10)[:, None]
    x = np.sin(t / 10)[:, None].copy()
    x[120:] += 0.3  # a loop seam: three times the largest per-frame change of the reference
    cap = np.abs(np.diff(ref[:100, 0])).max()
    assert np.abs(np.diff(x[:, 0])).max() > 2.5 * cap
    out, n = blend_seams(x, 100, ref[:100], width=30)
    d = np.abs(np.diff(out[:, 0]))
    assert n >= 1 and d.max() <= cap * (1 + 1e-9)
    np.testing.assert_array_equal(out[:101], x[:101])  # the recording untouched
    np.testing.assert_allclose(out[170:], x[170:], atol=1e-4)  # back on the model's path
    # nothing to do on a smooth continuation
    same, n0 = blend_seams(np.sin(t / 10)[:, None], 100, ref[:100], limit=1.01)
    assert n0 == 0 and np.array_equal(same, np.sin(t / 10)[:, None])


def test_match_spread_brings_channels_into_the_band():
    rng = np.random.default_rng(1)
    ref = rng.normal(0, 2.0, (300, 3))
    cont = np.column_stack([rng.normal(5, 1.0, 600), rng.normal(0, 2.0, 600), rng.normal(0, 4.0, 600)])
    x = np.vstack([ref, cont])
    out, picked = match_spread(x, 299, ref, band=(0.85, 1.15))
    assert picked == [0, 2]
    ratio = out[300:].std(axis=0) / ref.std(axis=0)
    np.testing.assert_allclose(ratio[[0, 2]], [0.85, 1.15], rtol=1e-9)
    assert np.array_equal(out[:300], ref) and np.array_equal(out[300:, 1], cont[:, 1])
    assert out[300:, 0].mean() == pytest.approx(5.0, abs=0.2)  # about the continuation's own mean
    short, none = match_spread(x[:350], 299, ref, min_frames=300)
    assert none == [] and np.array_equal(short, x[:350])


def test_plant_feet_reduces_sliding_and_keeps_speed(skel07, walk07):
    names = joint_names(skel07)
    v = walk07.values.copy()
    t = np.arange(len(v))
    col = skel07.channel_names().index("root.TX")
    slid = v.copy()
    slid[150:, col] += 0.6 * np.sin(2 * np.pi * t[150:] / 40)  # a root wobble that makes planted feet slide
    out, shift = plant_feet(skel07, slid, 149, fps=120.0, gain=1.0)
    assert np.array_equal(out[:150], slid[:150]) and shift > 0
    p_slid, p_out = forward_kinematics(skel07, slid[150:]), forward_kinematics(skel07, out[150:])
    assert foot_skating(p_out, names, 120.0) < 0.8 * foot_skating(p_slid, names, 120.0)
    assert forward_speed(p_out, 120.0) == pytest.approx(forward_speed(p_slid, 120.0), rel=0.03)
