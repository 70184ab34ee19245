"""ASF reader: real CMU files, line endings, formatting variants, malformed input."""

from __future__ import annotations

import numpy as np
import pytest

from chaosynth.errors import InputError, ParameterError
from chaosynth.mocap.asf import parse_asf, read_asf

SHARED_SUBJECTS = ["02.asf", "07.asf"]


def test_bundled_07(skel07):
    s = skel07
    assert s.name == "VICON"
    assert s.units.length == 0.45 and s.units.mass == 1.0 and s.units.angle == "deg"
    assert s.root_order == ("TX", "TY", "TZ", "RX", "RY", "RZ")
    assert s.root_axis == "XYZ"
    assert len(s.bones) == 30
    assert s.bone_names[0] == "lhipjoint" and s.bone_names[-1] == "rthumb"
    femur = s.bone("lfemur")
    assert femur.id == 2
    np.testing.assert_array_equal(femur.direction, [0.34202, -0.939693, 0])
    assert femur.length == 6.92462
    np.testing.assert_array_equal(femur.axis, [0, 0, 20])
    assert femur.axis_order == "XYZ"
    assert femur.dof == ("rx", "ry", "rz")
    assert femur.limits == ((-160.0, 20.0), (-70.0, 70.0), (-60.0, 70.0))
    assert s.bone("lhipjoint").dof == () and s.bone("lhipjoint").limits == ()
    assert s.hierarchy["lhipjoint"] == "root" and s.hierarchy["lthumb"] == "lwrist"
    assert s.children("thorax") == ("lowerneck", "lclavicle", "rclavicle")
    assert "BodyBuilder" in s.documentation
    assert s.source == "07.asf"


def test_channels_of_cmu(skel07):
    names = skel07.channel_names()
    assert len(names) == 62 == skel07.n_channels
    assert names[:7] == ["root.TX", "root.TY", "root.TZ", "root.RX", "root.RY", "root.RZ", "lowerback.rx"]
    assert names[-1] == "ltoes.rx"
    lim = skel07.channel_limits()
    assert lim.shape == (62, 2)
    assert np.all(np.isinf(lim[:6]))
    assert tuple(lim[names.index("ltibia.rx")]) == (-10.0, 170.0)
    ang = skel07.angle_channels()
    assert ang.shape == (62,) and ang.sum() == 59
    assert not ang[:3].any() and ang[3:].all()
    sl = skel07.channel_slices()
    assert names[sl["lfoot"]] == ["lfoot.rx", "lfoot.rz"]


def test_crlf_gives_identical_skeleton(samples, tmp_path):
    raw = (samples / "07.asf").read_bytes()
    assert b"\r\n" not in raw
    crlf = tmp_path / "07.asf"
    crlf.write_bytes(raw.replace(b"\n", b"\r\n"))
    assert read_asf(crlf) == read_asf(samples / "07.asf")


@pytest.mark.parametrize("fname", SHARED_SUBJECTS)
def test_shared_files_parse(shared_data, fname):
    s = read_asf(shared_data / "cmu-mocap-asf-amc" / fname)
    assert len(s.bones) == 30 and s.n_channels == 62


def test_subjects_differ_only_in_geometry(shared_data):
    a = read_asf(shared_data / "cmu-mocap-asf-amc" / "02.asf")
    b = read_asf(shared_data / "cmu-mocap-asf-amc" / "07.asf")
    assert a.channel_names() == b.channel_names()
    assert a != b
    assert a.bone("lfemur").length != b.bone("lfemur").length


TINY = """\
# a comment line
:version 1.10
:name tiny   # trailing comment
:units
  mass 1.0
  length 1.0
  angle deg

:documentation
  free text: with # a hash and : colons
  second line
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
     length 2
     axis 0 0 0 XYZ
     dof rx ry rz
     limits (-10 10) (-20.5 20)
            (-inf inf)
  end
  begin
     id 2
     name b
     direction 1 0 0
     length 1
     axis 0 0 90   ZYX
  end
:hierarchy
  begin
    root a
    a b
  end
"""


def test_formatting_variants():
    s = parse_asf(TINY, name="tiny.asf")
    assert s.name == "tiny"
    assert s.bone("a").limits == ((-10, 10), (-20.5, 20), (-np.inf, np.inf))
    assert s.bone("b").dof == () and s.bone("b").axis_order == "ZYX"
    assert s.channel_names() == ["root.TX", "root.TY", "root.TZ", "root.RX", "root.RY", "root.RZ",
                                 "a.rx", "a.ry", "a.rz"]  # fmt: skip
    assert "second line" in s.documentation
    assert parse_asf(TINY.replace("\n", "\r\n")) == parse_asf(TINY)


def test_radians_converted_to_degrees():
    s = parse_asf(TINY.replace("angle deg", "angle rad").replace("0 0 90   ZYX", "0 0 1.5707963267948966 ZYX")
                  .replace("(-10 10)", "(-1 1)"))  # fmt: skip
    assert s.units.angle == "rad"
    np.testing.assert_allclose(s.bone("b").axis, [0, 0, 90])
    np.testing.assert_allclose(s.bone("a").limits[0], np.rad2deg([-1, 1]))


def test_bone_lookup_error(skel07):
    with pytest.raises(ParameterError, match="lfoo"):
        skel07.bone("lfoo")


@pytest.mark.parametrize(
    "old, new, line, words",
    [
        ("length 2\n", "length two\n", 22, "'two' is not a number"),
        ("(-20.5 20)", "(-20.5 20) (1 2)", 25, "3 dof but 4 limits"),
        ("    a b\n", "    a c\n", 38, "'c' is not a bone"),
        ("    a b\n", "", 0, "bone 'b' is not in the :hierarchy"),
        ("     dof rx ry rz", "     dof rx qq rz", 24, "dof"),
        ("direction 1 0 0", "direction 1 0", 31, "direction needs 3 numbers"),
        ("  end\n  begin\n     id 2", "  begin\n     id 2", 27, "missing 'end'"),
        ("   axis XYZ\n", "   axis XYQ\n", 14, "root axis"),
        ("(-10 10)", "(10 -10)", 25, "lower bound above"),
        ("length 2\n", "length -2\n", 22, "bone length -2 is negative"),
        ("length 2\n", "length nan\n", 22, "length 'nan' is not a finite number"),
        ("direction 1 0 0", "direction 1 NaN 0", 31, "direction 'NaN' is not a finite number"),
        ("(-10 10)", "(nan 10)", 25, "limit 'nan' is not a finite number"),
    ],
)
def test_malformed_asf(old, new, line, words):
    assert old in TINY
    text = TINY.replace(old, new)
    with pytest.raises(InputError) as info:
        parse_asf(text, name="bad.asf")
    msg = str(info.value)
    assert msg.startswith("bad.asf line ")
    if line:
        assert msg.startswith(f"bad.asf line {line}:"), msg
    assert words in msg


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="nothere.asf"):
        read_asf(tmp_path / "nothere.asf")


def test_infinite_limits_are_accepted():
    text = TINY.replace("(-10 10)", "(-inf inf)")
    skel = parse_asf(text, name="inf.asf")
    assert np.isinf(skel.channel_limits()).any()
