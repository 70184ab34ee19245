"""Gait metrics (chaosynth.mocap.gait) on synthetic feet whose answers are known by construction, and on walk 07_01."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.mocap.gait import FEET, find_feet, foot_heights, foot_skating, forward_speed, gait_period
from chaosynth.mocap.skeleton import joint_names

FPS = 120.0


def _feet_walk() -> np.ndarray:
    """Two seconds of two joints ("lfoot", "rfoot"): the left one planted, one 40-frame swing, planted again;
    the right one slides along the ground at 0.5 m/s throughout."""
    t = 240
    p = np.zeros((t, 2, 3))
    swing = np.arange(100, 141)
    p[swing, 0, 1] = 0.3
    p[swing, 0, 0] = 5.0 * (swing - 100) / FPS  # 5 m/s in the air
    p[141:, 0, 0] = p[140, 0, 0]
    p[:, 1, 0] = 0.5 * np.arange(t) / FPS
    p[:, 1, 2] = 0.2
    return p


def test_gait_period_of_a_sine_and_of_its_two_feet():
    t = np.arange(1200) / FPS
    h = np.sin(2 * np.pi * t / 1.1)
    assert gait_period(h, FPS) == pytest.approx(1.1, rel=2e-3)
    both = np.column_stack([h, np.sin(2 * np.pi * t / 1.1 + np.pi)])  # feet half a stride apart: same period
    assert gait_period(both, FPS) == pytest.approx(1.1, rel=2e-3)
    assert gait_period(h, FPS, max_period=1.0) != pytest.approx(1.1, rel=0.05)  # the peak is outside the range


def test_gait_period_without_a_peak_is_nan():
    t = np.arange(600) / FPS
    assert np.isnan(gait_period(t, FPS))  # a ramp: no autocorrelation peak
    assert np.isnan(gait_period(np.ones(600), FPS))  # nothing moves


def test_forward_speed_is_net_horizontal_distance_over_time():
    t = np.arange(361) / FPS
    p = np.zeros((361, 2, 3))
    p[:, 0, 0] = 1.3 * 0.6 * t  # 1.3 m/s along (0.6, 0.8) on the ground plane
    p[:, 0, 2] = 1.3 * 0.8 * t
    p[:, 0, 1] = 1.0 + 0.05 * np.sin(2 * np.pi * t)  # bobbing up and down does not count
    assert forward_speed(p, FPS) == pytest.approx(1.3, rel=1e-12)
    assert forward_speed(p, FPS, joint=1) == 0.0
    with pytest.raises(ParameterError, match="2 frames"):
        forward_speed(p[:1], FPS)


def test_foot_heights_take_each_foots_lowest_joint():
    p = np.zeros((3, 4, 3))
    p[:, :, 1] = [[0.1, 0.05, 0.2, 0.3], [0.0, 0.4, 0.5, -0.1], [1.0, 2.0, 3.0, 4.0]]
    h = foot_heights(p, ["a", "b", "c", "d"], feet=(("a", "b"), ("c", "d")))
    assert h.tolist() == [[0.05, 0.2], [0.0, -0.1], [1.0, 3.0]]
    assert foot_heights(p, ["a", "b", "c", "d"], feet=("d",)).tolist() == [[0.3], [-0.1], [4.0]]
    with pytest.raises(ParameterError, match="not in joint_names"):
        foot_heights(p, ["a", "b", "c", "d"])  # the CMU feet are not there
    with pytest.raises(ParameterError, match="3 names for 4 joints"):
        foot_heights(p, ["a", "b", "c"], feet=("a",))


def test_foot_skating_counts_ground_frames_only():
    p = _feet_walk()
    names = ["lfoot", "rfoot"]
    assert foot_skating(p, names, FPS, feet=("lfoot",)) == 0.0  # the fast swing is in the air
    assert foot_skating(p, names, FPS, feet=("rfoot",)) == pytest.approx(0.5, rel=1e-12)
    # pooled: 199 planted frames of the left foot and 240 sliding frames of the right one
    assert foot_skating(p, names, FPS) == pytest.approx(0.5 * 240 / (199 + 240), rel=1e-12)
    with pytest.raises(ParameterError, match="3 frames"):
        foot_skating(p[:2], names, FPS)
    with pytest.raises(ParameterError, match="expected shape"):
        foot_skating(p[:, :, :2], names, FPS)


def test_gait_period_of_a_sine():
    t = np.arange(600) / 120.0
    assert gait_period(np.sin(2 * np.pi * t / 1.1), 120.0) == pytest.approx(1.1, rel=0.01)
    assert np.isnan(gait_period(np.zeros(600), 120.0))
    with pytest.raises(ParameterError, match="fps"):
        gait_period(np.zeros(10), 0.0)


def test_foot_heights_unknown_joint(walk07_positions, skel07):
    with pytest.raises(ParameterError, match="lhoof"):
        foot_heights(walk07_positions, joint_names(skel07), feet=("lhoof",))


def test_find_feet_of_the_cmu_skeleton(skel07):
    assert find_feet(skel07) == (FEET, ("lfoot", "rfoot"))


def test_gait_metrics_of_real_walk(skel07, walk07_positions):
    p = walk07_positions
    names = joint_names(skel07)
    h = foot_heights(p, names)
    assert h.shape == (316, 2)
    assert -0.02 < h.min() < 0.02
    left, right = gait_period(h[:, 0], 120.0), gait_period(h[:, 1], 120.0)
    assert 0.95 < left < 1.2 and 0.95 < right < 1.2  # measured 1.057 s and 1.079 s per stride
    assert 0.45 < gait_period(h.sum(axis=1), 120.0) < 0.6  # both feet: one step, 0.523 s
    assert 1.2 < forward_speed(p, 120.0) < 1.5  # 1.36 m/s
    skate = foot_skating(p, names, 120.0)
    assert skate < 0.2  # 0.12 m/s
    # the same pose slid along the path skates at walking speed
    frozen = p[:1] - p[:1, :1] + p[:, :1]
    assert foot_skating(frozen, names, 120.0) > 1.0
