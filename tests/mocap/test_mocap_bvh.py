"""BVH export: round trip of hierarchy and numbers, FK agreement with the ASF, errors."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.errors import InputError, ParameterError
from chaosynth.mocap.bvh import UNITS, bvh_forward_kinematics, bvh_motion, read_bvh, write_bvh


def _asf_points_from_bvh(skel, bvh, joints, ends):
    """ASF joints (root + bone ends) from BVH joints (bone starts) and End Sites."""
    end_of = {bvh.names[p]: e for e, (p, _) in enumerate(bvh.end_sites)}
    cols = [joints[:, 0]]
    for b in skel.bone_names:
        kids = skel.children(b)
        cols.append(joints[:, bvh.names.index(kids[0])] if kids else ends[:, end_of[b]])
    return np.stack(cols, axis=1)


@pytest.fixture(scope="module")
def written(tmp_path_factory, skel07, walk07):
    path = tmp_path_factory.mktemp("bvh") / "walk.bvh"
    write_bvh(path, skel07, walk07.values, 120.0)
    return path


def test_hierarchy_round_trip(written, skel07):
    b = read_bvh(written)
    assert b.names[0] == "root" and sorted(b.names[1:]) == sorted(skel07.bone_names)
    for j, name in enumerate(b.names[1:], 1):
        assert b.names[b.parents[j]] == skel07.hierarchy[name]
        parent = skel07.hierarchy[name]
        if parent == "root":
            expected = np.zeros(3)
        else:
            pb = skel07.bone(parent)
            expected = pb.length * pb.direction * skel07.units.metres_per_unit * UNITS["cm"]
        np.testing.assert_allclose(b.offsets[j], expected, atol=5e-7)
    assert b.channels[0] == ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")
    assert all(c == ("Zrotation", "Xrotation", "Yrotation") for c in b.channels[1:])
    leaves = sorted(n for n in skel07.bone_names if not skel07.children(n))
    assert sorted(b.names[p] for p, _ in b.end_sites) == leaves == sorted(
        ["ltoes", "rtoes", "head", "lfingers", "lthumb", "rfingers", "rthumb"])  # fmt: skip
    assert b.fps == pytest.approx(120.0, rel=1e-12)


def test_motion_numbers_round_trip(written, skel07, walk07):
    b = read_bvh(written)
    assert b.motion.shape == (316, 6 + 3 * 30)
    expected = bvh_motion(skel07, walk07.values)
    assert np.abs(b.motion - expected).max() <= 5e-7 + 1e-9
    assert np.abs(np.diff(b.motion[:, 3:], axis=0)).max() < 180  # unwrapped curves


@pytest.mark.parametrize("order", ["ZXY", "ZYX"])
def test_bvh_fk_matches_asf_fk(tmp_path, skel07, walk07, walk07_positions, order):
    path = tmp_path / f"walk_{order}.bvh"
    write_bvh(path, skel07, walk07.values, 120.0, rotation_order=order, units="m")
    b = read_bvh(path)
    assert b.channels[1] == tuple(f"{a}rotation" for a in order)
    joints, ends = bvh_forward_kinematics(b)
    pts = _asf_points_from_bvh(skel07, b, joints, ends)
    err = np.linalg.norm(pts - walk07_positions, axis=-1).max()
    assert err < 1e-3, err  # measured: under 3e-6 m (6 decimals of metres)


def test_crlf_bvh(written, tmp_path):
    crlf = tmp_path / "crlf.bvh"
    crlf.write_bytes(written.read_bytes().replace(b"\n", b"\r\n"))
    a, b = read_bvh(written), read_bvh(crlf)
    assert a.names == b.names and np.array_equal(a.motion, b.motion)


def test_bad_rotation_order(tmp_path, skel07, walk07):
    with pytest.raises(ParameterError, match="rotation_order"):
        write_bvh(tmp_path / "x.bvh", skel07, walk07.values[:2], 120.0, rotation_order="ZZY")
    with pytest.raises(ParameterError, match="units"):
        write_bvh(tmp_path / "x.bvh", skel07, walk07.values[:2], 120.0, units="furlong")


@pytest.mark.parametrize(
    "old, new, words",
    [
        ("OFFSET 0 0 0", "OFFSET 0 zero 0", "'zero' is not a number"),
        ("CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation", "unknown channel 'Wrotation'"),
        ("Frames: 3", "Frames: 4", "declares 4 frames but has 3"),
    ],
)
def test_malformed_bvh(tmp_path, skel07, walk07, old, new, words):
    good = tmp_path / "good.bvh"
    write_bvh(good, skel07, walk07.values[:3], 120.0)
    text = good.read_text()
    assert old in text
    bad = tmp_path / "bad.bvh"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(InputError, match=r"^bad\.bvh line \d+: ") as info:
        read_bvh(bad)
    assert words in str(info.value)


def test_short_motion_line(tmp_path, skel07, walk07):
    good = tmp_path / "good.bvh"
    write_bvh(good, skel07, walk07.values[:3], 120.0)
    lines = good.read_text().split("\n")
    lines[-3] = " ".join(lines[-3].split()[:-1])
    bad = tmp_path / "short.bvh"
    bad.write_text("\n".join(lines))
    with pytest.raises(InputError, match=rf"^short\.bvh line {len(lines) - 2}: motion line has 95 values, expected 96"):
        read_bvh(bad)
