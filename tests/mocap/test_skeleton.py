"""Forward kinematics: a hand-checked tiny skeleton and the real CMU walk."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.errors import ParameterError
from chaosynth.mocap.asf import parse_asf
from chaosynth.mocap.rotations import axis_rotation
from chaosynth.mocap.skeleton import (
    bone_lengths,
    forward_kinematics,
    global_rotations,
    joint_names,
    parent_indices,
)

# length unit 0.0254 makes one file unit one metre.
TINY = """\
:version 1.10
:name tiny
:units
  mass 1.0
  length 0.0254
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name a
     direction 0 1 0
     length 1
     axis 0 0 0 XYZ
     dof rx ry rz
  end
  begin
     id 2
     name b
     direction 1 0 0
     length 1
     axis 0 0 90 XYZ
     dof rx
  end
  begin
     id 3
     name c
     direction 0 0 1
     length 2
     axis 0 0 0 XYZ
  end
:hierarchy
  begin
    root a c
    a b
  end
"""
#           TX TY TZ RX RY RZ a.rx a.ry a.rz b.rx
POSES = [
    ([0, 0, 0, 0, 0, 0, 0, 0, 0, 0], [(0, 0, 0), (0, 1, 0), (1, 1, 0), (0, 0, 2)]),
    ([1, 2, 3, 0, 0, 0, 0, 0, 0, 0], [(1, 2, 3), (1, 3, 3), (2, 3, 3), (1, 2, 5)]),
    # a bent 90° about Z: its end swings to -X, b (no motion) follows it
    ([0, 0, 0, 0, 0, 0, 0, 0, 90, 0], [(0, 0, 0), (-1, 0, 0), (-1, 1, 0), (0, 0, 2)]),
    # b.rx in its local frame C = Rz(90) is a rotation about world Y: (1,0,0) -> (0,0,-1)
    ([0, 0, 0, 0, 0, 0, 0, 0, 0, 90], [(0, 0, 0), (0, 1, 0), (0, 1, -1), (0, 0, 2)]),
    # root turned 90° about Y: c (0,0,2) -> (2,0,0), b (1,0,0) -> (0,0,-1)
    ([0, 0, 0, 0, 90, 0, 0, 0, 0, 0], [(0, 0, 0), (0, 1, 0), (0, 1, -1), (2, 0, 0)]),
    # a.rx then a.ry (applied in dof order): (0,1,0) -Rx90-> (0,0,1) -Ry90-> (1,0,0)
    ([0, 0, 0, 0, 0, 0, 90, 90, 0, 0], [(0, 0, 0), (1, 0, 0), (1, 0, -1), (0, 0, 2)]),
]


@pytest.fixture(scope="module")
def tiny():
    return parse_asf(TINY, name="tiny.asf")


def test_tiny_names(tiny):
    assert joint_names(tiny) == ["root", "a", "b", "c"]
    np.testing.assert_array_equal(parent_indices(tiny), [-1, 0, 1, 0])
    assert tiny.channel_names()[6:] == ["a.rx", "a.ry", "a.rz", "b.rx"]


@pytest.mark.parametrize("values, expected", POSES)
def test_tiny_hand_checked(tiny, values, expected):
    pos = forward_kinematics(tiny, np.array(values, dtype=float))
    assert pos.shape == (4, 3)
    np.testing.assert_allclose(pos, expected, atol=1e-12)


def test_tiny_vectorised_and_rotations(tiny):
    values = np.array([p[0] for p in POSES], dtype=float)
    pos = forward_kinematics(tiny, values)
    assert pos.shape == (len(POSES), 4, 3)
    np.testing.assert_allclose(pos, [p[1] for p in POSES], atol=1e-12)
    rot = global_rotations(tiny, values)
    np.testing.assert_allclose(rot[3, 2], axis_rotation("Y", 90), atol=1e-12)


def test_units_to_metres():
    s = parse_asf(TINY.replace("length 0.0254", "length 0.45"))
    pos = forward_kinematics(s, np.zeros(10))
    np.testing.assert_allclose(pos[1], [0, 0.0254 / 0.45, 0])
    raw = forward_kinematics(s, np.zeros(10), metres=False)
    np.testing.assert_allclose(raw[1], [0, 1, 0])


def test_root_position_offset():
    s = parse_asf(TINY.replace("position 0 0 0", "position 1 0 0"))
    np.testing.assert_allclose(forward_kinematics(s, np.zeros(10))[0], [1, 0, 0])


def test_root_orientation_is_a_local_frame():
    # orientation Rz(90) turns RX into a rotation about world Y, like a bone's axis
    s = parse_asf(TINY.replace("orientation 0 0 0", "orientation 0 0 90"))
    v = np.zeros(10)
    v[3] = 90
    np.testing.assert_allclose(forward_kinematics(s, v)[3], [2, 0, 0], atol=1e-12)


def test_bad_values_shape(tiny):
    with pytest.raises(ParameterError, match=r"\(T, 10\)"):
        forward_kinematics(tiny, np.zeros((3, 9)))


def test_walk_bone_lengths_constant(skel07, walk07_positions):
    p = walk07_positions
    assert p.shape == (316, 31, 3)
    measured = bone_lengths(skel07, p)
    norms = np.array([np.linalg.norm(b.direction) for b in skel07.bones])
    expected = bone_lengths(skel07) * norms
    assert np.abs(measured - expected).max() < 1e-9
    assert 0.35 < bone_lengths(skel07)[skel07.bone_names.index("lfemur")] < 0.45


def test_walk_feet_on_a_ground_plane(skel07, walk07_positions):
    """The lowest foot point of each quarter second lies on one plane (the CMU floor tilts ~1°)."""
    p = walk07_positions
    names = joint_names(skel07)
    feet = [names.index(j) for j in ("ltibia", "lfoot", "ltoes", "rtibia", "rfoot", "rtoes")]
    low_y, low_z = [], []
    for k in range(0, 316 - 29, 30):
        seg = p[k : k + 30][:, feet]
        t, j = np.unravel_index(np.argmin(seg[..., 1]), seg.shape[:2])
        low_y.append(seg[t, j, 1])
        low_z.append(seg[t, j, 2])
    a = np.column_stack([np.ones(len(low_z)), low_z])
    coef, *_ = np.linalg.lstsq(a, low_y, rcond=None)
    residual = np.abs(np.asarray(low_y) - a @ coef)
    assert residual.max() < 0.03  # measured 0.019 m
    assert abs(coef[0]) < 0.06 and abs(coef[1]) < 0.05  # 0.031 m, slope 0.019
    # the body is upright: head well above the root, root well above the feet
    head, root = p[:, names.index("head"), 1], p[:, 0, 1]
    assert np.all(head - root > 0.5) and np.all(root - p[:, feet, 1].min(axis=1) > 0.75)
    # walking along +Z, about 3.6 m
    assert 3.0 < p[-1, 0, 2] - p[0, 0, 2] < 4.0
