"""BVH as input: any common layout read faithfully, FK of the skeleton built from it, round trips, CLI, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.spatial.transform import Rotation

from chaosynth.cli.main import main
from chaosynth.errors import InputError
from chaosynth.mocap.amc import read_amc
from chaosynth.mocap.asf import read_asf
from chaosynth.mocap.bvh import bvh_forward_kinematics, read_bvh, write_bvh, write_bvh_like
from chaosynth.mocap.bvhmotion import bvh_skeleton, synthesize_bvh
from chaosynth.mocap.gait import find_feet
from chaosynth.mocap.skeleton import forward_kinematics, joint_names

#: A hand-written BVH: rotations before positions at the root (ZYX), XYZ and YXZ joints, a position
#: channel on a non-root joint, a root away from the origin, End Sites, tabs and spaces mixed.
HAND = """HIERARCHY
ROOT Hips
{
\tOFFSET 10.5 92.0 -3.25
\tCHANNELS 6 Zrotation Yrotation Xrotation Xposition Yposition Zposition
\tJOINT Spine
\t{
\t\tOFFSET 0 12 0
  \t\tCHANNELS 3 Xrotation Yrotation Zrotation
\t\tJOINT Head
\t\t{
\t\t\tOFFSET 0 30 2
\t\t\tCHANNELS 4 Yposition Yrotation Xrotation Zrotation
\t\t\tEnd Site
\t\t\t{
\t\t\t\tOFFSET 0 15 0
\t\t\t}
\t\t}
\t}
\tJOINT LeftLeg
\t{
\t\tOFFSET 9 -5 0
\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\tJOINT LeftFoot
\t\t{
\t\t\tOFFSET 0 -80 0
\t\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\t\tEnd Site
\t\t\t{
\t\t\t\tOFFSET 0 -7 12
\t\t\t}
\t\t}
\t}
\tJOINT RightLeg
\t{
\t\tOFFSET -9 -5 0
\t\tCHANNELS 3 Xrotation Yrotation Zrotation
\t\tJOINT RightFoot
\t\t{
\t\t\tOFFSET 0 -80 0
\t\t\tCHANNELS 3 Xrotation Yrotation Zrotation
\t\t\tEnd Site
\t\t\t{
\t\t\t\tOFFSET 0 -7 12
\t\t\t}
\t\t}
\t}
}
MOTION
Frames: {n}
Frame Time: 0.033333
"""

N_CH = 6 + 3 + 4 + 3 * 4


def _hand_motion(n=40, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(n)[:, None]
    m = 20 * np.sin(2 * np.pi * t / 15 + rng.uniform(0, 6, N_CH)) + rng.normal(0, 1, (n, N_CH))
    m[:, 3:6] = [[1.5 * k, 0.5 * np.sin(k), 0.8 * k] for k in range(n)]  # root positions (after rotations)
    m[:, 9] = 2 * np.sin(t[:, 0] / 5)  # Head Yposition
    return np.round(m, 4)


def _write_hand(path, motion, *, crlf=False, sep=" "):
    text = HAND.replace("{n}", str(len(motion))) + "\n".join(sep.join(f"{x:.4f}" for x in row) for row in motion)
    text += "\n"
    if crlf:
        text = text.replace("\n", "\r\n")
    path.write_bytes(text.encode())
    return path


def _reference_fk(motion):
    """Joint positions of HAND by scipy (intrinsic Euler in channel order), independent of chaosynth."""
    joints = {  # name: (parent, offset, channels)
        "Hips": (
            None,
            [10.5, 92.0, -3.25],
            ["Zrotation", "Yrotation", "Xrotation", "Xposition", "Yposition", "Zposition"],
        ),  # fmt: skip
        "Spine": ("Hips", [0, 12, 0], ["Xrotation", "Yrotation", "Zrotation"]),
        "Head": ("Spine", [0, 30, 2], ["Yposition", "Yrotation", "Xrotation", "Zrotation"]),
        "LeftLeg": ("Hips", [9, -5, 0], ["Zrotation", "Yrotation", "Xrotation"]),
        "LeftFoot": ("LeftLeg", [0, -80, 0], ["Zrotation", "Yrotation", "Xrotation"]),
        "RightLeg": ("Hips", [-9, -5, 0], ["Xrotation", "Yrotation", "Zrotation"]),
        "RightFoot": ("RightLeg", [0, -80, 0], ["Xrotation", "Yrotation", "Zrotation"]),
    }
    order = ["Hips", "Spine", "Head", "LeftLeg", "LeftFoot", "RightLeg", "RightFoot"]
    col = 0
    pos, rot = {}, {}
    for name in order:
        parent, off, chs = joints[name]
        vals = motion[:, col : col + len(chs)]
        col += len(chs)
        off = np.tile(np.array(off, float), (len(motion), 1))
        axes = "".join(c[0] for c in chs if c.endswith("rotation"))
        angles = vals[:, [k for k, c in enumerate(chs) if c.endswith("rotation")]]
        for k, c in enumerate(chs):
            if c.endswith("position"):
                off[:, "XYZ".index(c[0])] += vals[:, k]
        local = Rotation.from_euler(axes, angles, degrees=True)  # upper case: intrinsic, first outermost
        if parent is None:
            pos[name], rot[name] = off, local
        else:
            pos[name] = pos[parent] + rot[parent].apply(off)
            rot[name] = rot[parent] * local
    return pos


@pytest.fixture
def hand(tmp_path):
    m = _hand_motion()
    return _write_hand(tmp_path / "hand.bvh", m), m


def test_hand_written_bvh_fk_matches_scipy(hand):
    path, m = hand
    bvh = read_bvh(path)
    assert bvh.names == ["Hips", "Spine", "Head", "LeftLeg", "LeftFoot", "RightLeg", "RightFoot"]
    np.testing.assert_array_equal(bvh.motion, m)
    assert bvh.fps == pytest.approx(30.0, rel=1e-4)
    model = bvh_skeleton(bvh)
    assert model.unit == "cm"
    ref = _reference_fk(m)
    pos = forward_kinematics(model.skeleton, model.values(), metres=False)
    names = joint_names(model.skeleton)
    joints, _ = bvh_forward_kinematics(bvh)
    for j, name in enumerate(bvh.names):
        k = 0 if j == 0 else names.index(name)
        np.testing.assert_allclose(pos[:, k], ref[name], atol=1e-9, err_msg=name)
        np.testing.assert_allclose(joints[:, j], ref[name], atol=1e-9, err_msg=name)
    np.testing.assert_array_equal(model.motion(model.values()), bvh.motion)


def test_feet_found_from_the_hierarchy(hand):
    model = bvh_skeleton(read_bvh(hand[0]))
    feet, balls = find_feet(model.skeleton)
    assert {f[1] for f in feet} == {"LeftFoot", "RightFoot"} and set(balls) == {"LeftFoot", "RightFoot"}
    assert {f[0] for f in feet} == {"LeftLeg", "RightLeg"}


@pytest.mark.parametrize("crlf, sep", [(False, " "), (True, " "), (False, "\t"), (True, "\t")])
def test_round_trip_keeps_the_layout(tmp_path, crlf, sep):
    m = _hand_motion()
    path = _write_hand(tmp_path / "in.bvh", m, crlf=crlf, sep=sep)
    bvh = read_bvh(path)
    assert bvh.text.newline == ("\r\n" if crlf else "\n") and bvh.text.number.sep == sep
    assert bvh.text.number.decimals == 4 and bvh.text.number.fixed
    # verbatim: the same bytes
    write_bvh_like(tmp_path / "same.bvh", bvh, bvh.motion)
    assert (tmp_path / "same.bvh").read_bytes() == path.read_bytes()
    # formatted: every row written from the numbers, read back to the same numbers and text
    write_bvh_like(tmp_path / "fmt.bvh", bvh, bvh.motion, keep=0)
    assert (tmp_path / "fmt.bvh").read_bytes() == path.read_bytes()
    back = read_bvh(tmp_path / "fmt.bvh")
    np.testing.assert_array_equal(back.motion, bvh.motion)
    # longer: the new Frames count, the hierarchy and Frame Time unchanged
    longer = np.vstack([bvh.motion, np.round(bvh.motion[-5:] + 0.5, 4)])
    write_bvh_like(tmp_path / "long.bvh", bvh, longer, keep=len(m))
    again = read_bvh(tmp_path / "long.bvh")
    np.testing.assert_array_equal(again.motion, longer)
    assert again.text.head[: again.text.frames_line] == bvh.text.head[: bvh.text.frames_line]
    assert again.text.head[again.text.frames_line].strip() == f"Frames: {len(longer)}"
    assert again.text.rows[: len(m)] == bvh.text.rows


@pytest.mark.parametrize("order", ["ZYX", "XYZ", "ZXY", "YXZ"])
def test_project_bvh_of_a_cmu_walk_reads_back_with_the_same_fk(tmp_path, skel07, walk07, walk07_positions, order):
    path = tmp_path / f"w_{order}.bvh"
    write_bvh(path, skel07, walk07.values, 120.0, rotation_order=order, decimals=9)
    bvh = read_bvh(path)
    model = bvh_skeleton(bvh)
    assert model.unit == "cm" and bvh.fps == pytest.approx(120.0)
    pos = forward_kinematics(model.skeleton, model.values())
    names = joint_names(model.skeleton)
    # the BVH joint of ASF bone b sits at b's start; the End Site of a leaf at its end
    for k, bone in enumerate(skel07.bone_names, 1):
        kids = skel07.children(bone)
        where = names.index(kids[0]) if kids else names.index(f"{bone}.end")
        err = np.abs(pos[:, where] - walk07_positions[:, k]).max()
        assert err < 1e-6, (bone, err)


@pytest.mark.slow
@pytest.mark.parametrize("trial", ["02_01", "07_01", "07_02", "07_09"])
def test_shared_walks_to_bvh_and_back(shared_data, tmp_path, trial):
    src = shared_data / "cmu-mocap-asf-amc"
    skel = read_asf(src / f"{trial[:2]}.asf")
    walk = read_amc(src / f"{trial}.amc", skel)
    path = tmp_path / f"{trial}.bvh"
    write_bvh(path, skel, walk.values, 120.0, decimals=9)
    bvh = read_bvh(path)
    model = bvh_skeleton(bvh)
    pos = forward_kinematics(model.skeleton, model.values())
    ref = forward_kinematics(skel, walk.values)
    names = joint_names(model.skeleton)
    for k, bone in enumerate(skel.bone_names, 1):
        kids = skel.children(bone)
        where = names.index(kids[0]) if kids else names.index(f"{bone}.end")
        assert np.abs(pos[:, where] - ref[:, k]).max() < 1e-6, bone
    joints, _ = bvh_forward_kinematics(bvh)
    for j, name in enumerate(bvh.names[1:], 1):
        assert np.abs(pos[:, names.index(name)] - joints[:, j] * 0.01).max() < 1e-9


def test_synthesis_keeps_the_file_values(hand):
    bvh = read_bvh(hand[0])
    motion, values, stats = synthesize_bvh(bvh_skeleton(bvh), 100)
    assert motion.shape == (100, N_CH) and stats["frames_synthesised"] == 60
    np.testing.assert_array_equal(motion[:40], bvh.motion)
    rot = [k for k, c in enumerate(c for chs in bvh.channels for c in chs) if c.endswith("rotation")]
    assert np.abs(np.diff(motion[39:, rot], axis=0)).max() < 90  # angles continue without wrapping jumps


# ------------------------------------------------------------------ CLI
def _run(*args):
    return CliRunner().invoke(main, ["mocap", *map(str, args)])


def _error_line(result) -> str:
    assert result.exit_code == 1, result.output
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("Error: ")
    return lines[0]


@pytest.fixture(scope="module")
def cmu_bvh(tmp_path_factory):
    """Two walks (07_01 bundled; 02_01 as ZYX from the shared data when present) written as BVH."""
    from pathlib import Path

    d = tmp_path_factory.mktemp("cmu_bvh")
    samples = Path(__file__).resolve().parents[2] / "samples"
    skel = read_asf(samples / "07.asf")
    write_bvh(d / "07_01.bvh", skel, read_amc(samples / "07_01.amc", skel).values, 120.0)
    out = [d / "07_01.bvh"]
    shared = Path(__file__).resolve().parents[3] / "shared" / "data" / "cmu-mocap-asf-amc"
    if (shared / "02.asf").is_file():
        s2 = read_asf(shared / "02.asf")
        write_bvh(d / "02_01.bvh", s2, read_amc(shared / "02_01.amc", s2).values, 120.0, rotation_order="ZYX",
                  units="in", decimals=4)  # fmt: skip
        out.append(d / "02_01.bvh")
    return out


def test_cli_on_bvh_walks_end_to_end(cmu_bvh, tmp_path):
    for path in cmu_bvh:
        src = read_bvh(path)
        t = len(src.motion)
        out = tmp_path / f"{path.stem}.out.bvh"
        r = _run(path, "--frames", 3 * t, "-o", out, "--json")
        assert r.exit_code == 0, r.output
        obj = json.loads(r.stdout)
        assert obj["outputs"]["bvh"] == str(out) and obj["frames_out"] == 3 * t and obj["fps"] == pytest.approx(120)
        q = obj["quality"]
        # the targets of the AMC walks hold on their BVH versions: skating 1.2x, jumps, std band, stride, speed
        assert all(q["passed"].values()), (path.name, q["passed"])
        back = read_bvh(out)
        assert back.names == src.names and back.channels == src.channels
        np.testing.assert_array_equal(back.offsets, src.offsets)
        assert back.frame_time == src.frame_time and len(back.motion) == 3 * t
        assert back.text.rows[:t] == src.text.rows  # the recording, as written
        assert back.text.head[: src.text.frames_line] == src.text.head[: src.text.frames_line]
        assert back.text.number == src.text.number


def test_cli_bvh_default_output_render_and_refusals(cmu_bvh, tmp_path):
    import shutil

    path = tmp_path / "walk.bvh"
    shutil.copy(cmu_bvh[0], path)
    gif = tmp_path / "walk.gif"
    r = _run(path, "--frames", 400, "--render", gif, "--render-fps", 10, "--size", "64x48", "-q")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "walk.synth.bvh").is_file() and gif.is_file()
    for extra, words in ((["--asf", tmp_path / "x.asf"], "--asf does not apply"),
                         (["--bvh", tmp_path / "x.bvh"], "--bvh does not apply"),
                         (["--fps", "30"], "--fps does not apply"),
                         (["--limits", "asf"], "no joint limits"),
                         (["-o", tmp_path / "x.amc"], ".bvh extension")):  # fmt: skip
        line = _error_line(_run(path, "--frames", 400, "-o", tmp_path / "n.bvh", *extra))
        assert words in line, line
    assert not (tmp_path / "n.bvh").exists()


def _bad(tmp_path, edit):
    m = _hand_motion()
    lines = (HAND.replace("{n}", str(len(m))) + "\n".join(" ".join(f"{x:.4f}" for x in r) for r in m)).split("\n")
    lines = edit(lines)
    p = tmp_path / "bad.bvh"
    p.write_text("\n".join(lines) + "\n")
    return p


def _find(lines, text):
    return next(i for i, ln in enumerate(lines) if text in ln)


@pytest.mark.parametrize(
    "edit, words",
    [
        (lambda ls: ls[:-3] + [ls[-3] + " 1.0"] + ls[-2:], "motion line has 26 values, expected 25"),
        (lambda ls: ls[:-3] + [" ".join(ls[-3].split()[:-1])] + ls[-2:], "motion line has 24 values, expected 25"),
        (lambda ls: [ln for ln in ls if ln.strip() != "MOTION"], "expected 'MOTION' after the hierarchy"),
        (lambda ls: ls[: _find(ls, "MOTION")], "no MOTION section"),
        (
            lambda ls: [("Frames: 0" if ln.startswith("Frames:") else ln) for ln in ls][: _find(ls, "Frame Time") + 1],
            "Frames: 0",
        ),
        (
            lambda ls: ls[:4] + [ls[4].replace("Xrotation", "Xrotashun")] + ls[5:],
            "unknown channel 'Xrotashun' of joint 'Hips'",
        ),
        (lambda ls: ls[:-5] + [ls[-5].replace(ls[-5].split()[3], "abc", 1)] + ls[-4:], "value 'abc' is not a number"),
        (lambda ls: ls[:-5] + [ls[-5].replace(ls[-5].split()[3], "nan", 1)] + ls[-4:], "NaN or infinite"),
    ],
)
def test_bad_bvh_is_a_one_line_error_with_the_line(tmp_path, edit, words):
    p = _bad(tmp_path, edit)
    lines = p.read_text().split("\n")
    with pytest.raises(InputError) as info:
        read_bvh(p)
    msg = str(info.value)
    assert msg.startswith("bad.bvh line ") and words in msg, msg
    lineno = int(msg.split()[2].rstrip(":"))
    assert 1 <= lineno <= len(lines)
    out = tmp_path / "out.bvh"
    line = _error_line(_run(p, "--frames", 100, "-o", out))
    assert line == f"Error: {msg}"
    assert not out.exists() and sorted(x.name for x in tmp_path.iterdir()) == ["bad.bvh"]


def test_bad_line_numbers_point_at_the_line(tmp_path):
    p = _bad(tmp_path, lambda ls: ls[:-3] + [ls[-3] + " 1.0"] + ls[-2:])
    n = len(p.read_text().split("\n")) - 1  # lines in the file
    with pytest.raises(InputError, match=rf"^bad\.bvh line {n - 2}: motion line has 26 values"):
        read_bvh(p)
    p = _bad(tmp_path, lambda ls: ls[:4] + [ls[4].replace("Xrotation", "Qrotation")] + ls[5:])
    with pytest.raises(InputError, match=r"^bad\.bvh line 5: unknown channel 'Qrotation'"):
        read_bvh(p)


def test_mutated_bvh_reads_or_raises_the_project_error(tmp_path):
    """Random byte flips, cuts and token swaps of a valid BVH: either read, or an InputError -- nothing else."""
    from hypothesis import HealthCheck, given, settings, strategies as st

    good = _write_hand(tmp_path / "good.bvh", _hand_motion(n=6)).read_bytes()

    @settings(max_examples=150, deadline=2000, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(st.lists(st.tuples(st.integers(0, len(good) - 1), st.integers(0, 255)), max_size=6),
           st.integers(1, len(good)))  # fmt: skip
    def check(flips, cut):
        data = bytearray(good[:cut])
        for pos, byte in flips:
            if pos < len(data):
                data[pos] = byte
        p = tmp_path / "fuzz.bvh"
        p.write_bytes(bytes(data))
        try:
            bvh = read_bvh(p)
        except InputError as exc:
            assert str(exc).startswith("fuzz.bvh") and "\n" not in str(exc)
            return
        try:
            bvh_skeleton(bvh)
        except InputError:
            pass

    check()
