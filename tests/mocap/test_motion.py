"""Motion encoding (encode/decode round trip) and clamping to limits (the gait metrics: test_gait.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

from chaosynth.errors import ParameterError
from chaosynth.mocap.motion import (
    MotionEncoding,
    clamp_to_limits,
    heading,
)
from chaosynth.mocap.rotations import applied_rotation, axis_rotation, wrap_degrees
from chaosynth.mocap.skeleton import forward_kinematics, root_transform


def _same_angles(a, b, skel, atol=1e-9):
    """Values equal, angle channels modulo 360."""
    d = a - b
    ang = skel.angle_channels()
    d[:, ang] = wrap_degrees(d[:, ang])
    return np.abs(d).max() <= atol, np.abs(d).max()


def test_walk_round_trip(skel07, walk07):
    x = walk07.values
    enc = MotionEncoding.fit(skel07, x)
    assert sorted(enc.carried_names) == sorted(
        ["lclavicle.ry", "lclavicle.rz", "rclavicle.ry", "rclavicle.rz", "lfingers.rx", "rfingers.rx"])  # fmt: skip
    s = enc.encode(x)
    assert s.shape == (316, 56) and enc.n_series == 56 and len(enc.series_names) == 56
    assert enc.series_names[:6] == ["root.vx", "root.vz", "root.TY", "root.yaw_rate", "root.pitch", "root.roll"]
    y = enc.decode(s, x[0])
    ok, err = _same_angles(y, x, skel07)
    assert ok, err
    # CMU values are already in (-180, 180]: equal without modulo, too
    assert np.abs(y - x).max() < 1e-9


def test_walk_series_is_stationary(skel07, walk07):
    x = walk07.values
    enc = MotionEncoding.fit(skel07, x)
    s = enc.encode(x)
    names = enc.series_names
    vz = s[:, names.index("root.vz")]
    vx = s[:, names.index("root.vx")]
    assert vz.min() > 0.05 and vz.mean() > 0.15 and abs(vx.mean()) < 0.2 * vz.mean()  # forward, not sideways
    # TZ itself drifts by 63 units; its encoding does not
    assert np.ptp(x[:, 2]) > 60 and np.ptp(vz) < 0.3


def test_repeated_series_keeps_walking(skel07, walk07):
    x = walk07.values
    enc = MotionEncoding.fit(skel07, x)
    s = enc.encode(x)
    y = enc.decode(np.vstack([s, s[1:]]), x[0])
    assert len(y) == 631
    one = np.hypot(*(x[-1, [0, 2]] - x[0, [0, 2]]))
    two = np.hypot(*(y[-1, [0, 2]] - y[0, [0, 2]]))
    assert 1.85 * one < two < 2.05 * one
    np.testing.assert_allclose(y[:316], x, atol=1e-9)


def test_continuation_recipe(skel07, walk07):
    x = walk07.values
    enc = MotionEncoding.fit(skel07, x[:200])
    s = enc.encode(x)
    cont = enc.decode(np.vstack([s[199:200], s[200:]]), x[199])[1:]
    np.testing.assert_allclose(cont, x[200:], atol=1e-6)  # carried columns at their mean


def test_heading_is_forward_vector_yaw():
    rng = np.random.default_rng(3)
    ang = rng.uniform(-60, 60, (50, 3))
    r = applied_rotation(ang, "XYZ")
    ypr = heading(r)
    f = r[:, :, 2]
    np.testing.assert_allclose(ypr[:, 0], np.rad2deg(np.arctan2(f[:, 0], f[:, 2])), atol=1e-9)
    back = axis_rotation("Y", ypr[:, 0]) @ axis_rotation("X", ypr[:, 1]) @ axis_rotation("Z", ypr[:, 2])
    np.testing.assert_allclose(back, r, atol=1e-12)


def _smooth(rng, t, n, amp):
    """n smooth channels: offsets plus two random sinusoids each."""
    tt = np.arange(t)[:, None]
    out = rng.uniform(-1, 1, n) * amp
    for _ in range(2):
        freq = rng.uniform(0.002, 0.05, n)
        out = out + rng.uniform(0, amp, n) * np.sin(2 * np.pi * freq * tt + rng.uniform(0, 6.3, n))
    return out


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    seed=st.integers(0, 2**32 - 1),
    t=st.integers(2, 160),
    turn=st.floats(-8.0, 8.0),
    # zero, or well above constant_tol: a spread near 1e-6 would be carried and only kept to 1e-6
    bone_amp=st.one_of(st.just(0.0), st.floats(0.1, 300.0)),
    tilt=st.one_of(st.just(0.0), st.floats(0.5, 45.0)),
)
def test_round_trip_random_smooth(skel07, seed, t, turn, bone_amp, tilt):
    rng = np.random.default_rng(seed)
    c = skel07.n_channels
    x = np.zeros((t, c))
    x[:, [0, 2]] = np.cumsum(_smooth(rng, t, 2, 1.0), axis=0)  # wandering on the ground
    x[:, 1] = 16 + _smooth(rng, t, 1, 1.0)[:, 0]
    x[:, 3] = _smooth(rng, t, 1, tilt)[:, 0]
    x[:, 5] = _smooth(rng, t, 1, tilt)[:, 0]
    x[:, 4] = turn * np.arange(t) + _smooth(rng, t, 1, 20.0)[:, 0]  # turning, may wind past 180
    x[:, 6:] = _smooth(rng, t, c - 6, bone_amp)  # large amplitudes cross ±180
    x[:, 3:] = wrap_degrees(x[:, 3:])  # as a file would hold them
    x[:, 6 + 3] = 7.5  # an exactly constant channel, carried
    # channels that barely move (a slow sinusoid over 2 frames) are carried, kept only to constant_tol:
    # every other bone channel must move well above it for the 1e-9 round trip to be the claim
    sd = x[:, 6:].std(axis=0)
    assume(np.all((sd == 0) | (sd > 1e-4)))
    # stay away from gimbal lock of the root Euler triple and of the heading split
    _, rot = root_transform(skel07, x)
    assume(np.min(np.abs(np.cos(np.deg2rad(x[:, 4])))) > 1e-3)
    assume(np.min(np.abs(np.cos(np.deg2rad(heading(rot)[:, 1])))) > 1e-3)
    enc = MotionEncoding.fit(skel07, x)
    assert "upperback.rx" in enc.carried_names
    y = enc.decode(enc.encode(x), x[0])
    ok, err = _same_angles(y, x, skel07)
    assert ok, err
    # decoded angles are wrapped to (-180, 180]
    ang = skel07.angle_channels()
    assert np.all(y[:, ang] > -180) and np.all(y[:, ang] <= 180)


def test_decode_limits_wrap(skel07, walk07):
    x = walk07.values.copy()
    col = skel07.channel_names().index("lwrist.ry")  # limits (-180, 0): centre -90
    x[:, col] = -170.0 + np.linspace(0, -15, len(x))  # crosses -180
    enc = MotionEncoding.fit(skel07, x)
    y_pm = enc.decode(enc.encode(x), x[0])
    y_lim = enc.decode(enc.encode(x), x[0], wrap="limits")
    assert y_pm[:, col].max() > 170  # wrapped to the other end
    np.testing.assert_allclose(y_lim[:, col], x[:, col], atol=1e-9)
    with pytest.raises(ParameterError, match="wrap"):
        enc.decode(enc.encode(x), x[0], wrap="none")


def test_decode_checks(skel07, walk07):
    enc = MotionEncoding.fit(skel07, walk07.values)
    with pytest.raises(ParameterError, match=r"\(T, 56\)"):
        enc.decode(np.zeros((4, 55)), walk07.values[0])
    with pytest.raises(ParameterError, match="initial_frame_values"):
        enc.decode(np.zeros((4, 56)), walk07.values[0, :10])


def test_clamp_to_limits(skel07, walk07):
    names = skel07.channel_names()
    x = walk07.values[:5].copy()
    x[0, names.index("ltibia.rx")] = 200.0  # limits (-10, 170): 200 is within 180 of centre 80
    x[1, names.index("ltibia.rx")] = -90.0
    x[2, names.index("lowerback.rx")] = 350.0  # limits (-20, 45): 350 wraps to -10
    x[3, 2] = 1e6  # root is unlimited
    y = clamp_to_limits(skel07, x)
    assert y[0, names.index("ltibia.rx")] == 170.0
    assert y[1, names.index("ltibia.rx")] == -10.0
    assert y[2, names.index("lowerback.rx")] == pytest.approx(-10.0)
    assert y[3, 2] == 1e6
    lim = skel07.channel_limits()
    assert np.all(y >= lim[:, 0]) and np.all(y <= lim[:, 1])
    assert x[0, names.index("ltibia.rx")] == 200.0  # input untouched


def test_clamp_to_given_limits_wraps_about_the_asf_middles(skel07, walk07):
    names = skel07.channel_names()
    k = names.index("lowerback.rx")  # ASF limits (-20, 45), middle 12.5
    x = walk07.values[:3].copy()
    x[:, k] = [350.0, 30.0, 100.0]
    lim = skel07.channel_limits().copy()
    lim[k] = (-5.0, 20.0)  # e.g. widened or narrowed to what a take reaches
    y = clamp_to_limits(skel07, x, lim)
    assert y[:, k].tolist() == pytest.approx([-5.0, 20.0, 20.0])  # 350 wraps to -10 first, then is clipped
    assert np.array_equal(clamp_to_limits(skel07, x, skel07.channel_limits()), clamp_to_limits(skel07, x))
    with pytest.raises(ParameterError, match="limits"):
        clamp_to_limits(skel07, x, lim[:-1])


def test_fk_of_decoded_walk_matches(skel07, walk07, walk07_positions):
    enc = MotionEncoding.fit(skel07, walk07.values)
    y = enc.decode(enc.encode(walk07.values), walk07.values[0])
    assert np.abs(forward_kinematics(skel07, y) - walk07_positions).max() < 1e-9
