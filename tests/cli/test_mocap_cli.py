"""``chaosynth mocap`` through click's CliRunner: outputs, skeleton lookup, JSON, determinism, bad input."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main

FRAMES = "420"


@pytest.fixture
def runner():
    return CliRunner()


@pytest.fixture
def walk_dir(samples, tmp_path):
    """07.asf and 07_01.amc copied into a scratch folder."""
    shutil.copy(samples / "07.asf", tmp_path / "07.asf")
    shutil.copy(samples / "07_01.amc", tmp_path / "07_01.amc")
    return tmp_path


def _run(runner, *args):
    return runner.invoke(main, ["mocap", *map(str, args)])


def _error_line(result) -> str:
    assert result.exit_code == 1, result.output
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("Error: ")
    return lines[0]


def test_default_output_skeleton_lookup_and_json(runner, walk_dir):
    r = _run(runner, walk_dir / "07_01.amc", "--frames", FRAMES, "--json")
    assert r.exit_code == 0, r.output
    out = walk_dir / "07_01.synth.amc"
    assert out.is_file()
    obj = json.loads(r.stdout)  # exactly one JSON object on stdout
    assert obj["skeleton"].endswith("07.asf") and obj["outputs"]["amc"] == str(out)
    assert obj["frames_out"] == 420 and obj["frames_in"] == 316 and obj["channels_embedded"] > 40
    assert obj["channels_carried"] and obj["lag"]["median"] >= 1 and obj["dim"]["median"] >= 1
    q = obj["quality"]
    assert q["passed"]["limits"] and q["passed"]["bone_lengths"]
    assert set(obj["timing"]) >= {"read", "synthesize", "write", "total"}

    from chaosynth.mocap.amc import read_amc
    from chaosynth.mocap.asf import read_asf

    m = read_amc(out, read_asf(walk_dir / "07.asf"))
    assert m.n_frames == 420 and np.array_equal(m.frame_numbers, np.arange(1, 421))


def test_same_stem_skeleton_is_preferred(runner, walk_dir, samples):
    shutil.copy(samples / "07.asf", walk_dir / "07_01.asf")
    (walk_dir / "07.asf").write_text("not a skeleton\n")
    r = _run(runner, walk_dir / "07_01.amc", "--frames", "330", "--json", "-q")
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["skeleton"].endswith("07_01.asf")


def test_missing_skeleton_is_a_clear_error(runner, walk_dir):
    (walk_dir / "07.asf").unlink()
    line = _error_line(_run(runner, walk_dir / "07_01.amc", "--frames", "400"))
    assert "07_01.amc" in line and "07.asf" in line and "--asf" in line
    assert not (walk_dir / "07_01.synth.amc").exists()


def test_explicit_asf_and_output(runner, walk_dir, tmp_path):
    other = tmp_path / "sub"
    other.mkdir()
    shutil.move(walk_dir / "07.asf", other / "skel.asf")
    out = tmp_path / "long.amc"
    r = _run(runner, walk_dir / "07_01.amc", "--asf", other / "skel.asf", "-o", out, "--frames", "350", "-q")
    assert r.exit_code == 0, r.output
    assert out.is_file() and r.stdout == ""


def test_deterministic_bytes(runner, walk_dir, tmp_path):
    a, b = tmp_path / "a.amc", tmp_path / "b.amc"
    for out in (a, b):
        r = _run(runner, walk_dir / "07_01.amc", "-o", out, "--frames", FRAMES, "-q")
        assert r.exit_code == 0, r.output
    assert a.read_bytes() == b.read_bytes()


def test_bvh_and_render_are_readable(runner, walk_dir, tmp_path):
    bvh, gif = tmp_path / "w.bvh", tmp_path / "w.gif"
    r = _run(runner, walk_dir / "07_01.amc", "--frames", "360", "--bvh", bvh, "--render", gif, "--size", "96x72",
             "--json", "-q")  # fmt: skip
    assert r.exit_code == 0, r.output
    from chaosynth.io.video import read_video
    from chaosynth.mocap.bvh import read_bvh

    b = read_bvh(bvh)
    assert b.motion.shape[0] == 360 and abs(b.fps - 120.0) < 1e-6
    clip = read_video(gif)
    assert clip.n_frames == 90 and clip.frames.shape[1:3] == (72, 96)  # 360 frames at 120 -> 30 fps
    assert json.loads(r.stdout)["outputs"]["render_frames"] == 90


def test_json_is_strict(runner, walk_dir, tmp_path):
    r = _run(runner, walk_dir / "07_01.amc", "-o", tmp_path / "h.amc", "--frames", "330", "--held-out", "--json", "-q")
    assert r.exit_code == 0, r.output
    assert "NaN" not in r.stdout and "Infinity" not in r.stdout
    obj = json.loads(r.stdout)
    assert obj["held_out"]["methods"]["multivariate"]["angle_deg"][2] is None  # 1 s is beyond the held-out third
    assert (
        obj["held_out"]["methods"]["zero-velocity"]["angle_deg"][1]
        > obj["held_out"]["methods"]["multivariate"]["angle_deg"][1]
    )


def test_univariate_and_start(runner, walk_dir, tmp_path):
    out = tmp_path / "u.amc"
    r = _run(runner, walk_dir / "07_01.amc", "-o", out, "--frames", "300", "--start", "250", "--univariate",
             "--json")  # fmt: skip
    assert r.exit_code == 0, r.output
    obj = json.loads(r.stdout)
    assert obj["univariate"] and obj["start"] == 250 and obj["frames_out"] == 300


def test_positions_csv(runner, tmp_path, skel07, walk07):
    from chaosynth.mocap.skeleton import forward_kinematics, joint_names

    pos = forward_kinematics(skel07, walk07.values)[:, ::2]  # 16 joints
    names = joint_names(skel07)[::2]
    header = ",".join(f"{n}.{a}" for n in names for a in "xyz")
    inp = tmp_path / "walk.csv"
    np.savetxt(inp, pos.reshape(len(pos), -1), delimiter=",", header=header, comments="")
    r = _run(runner, "--positions", inp, "--frames", "500", "--reference-joint", "root", "--json")
    assert r.exit_code == 0, r.output
    out = tmp_path / "walk.synth.csv"
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert out.read_text().splitlines()[0] == header and data.shape == (500, pos.shape[1] * 3)
    np.testing.assert_allclose(data[:316], pos.reshape(316, -1), atol=1e-8)
    obj = json.loads(r.stdout)
    assert obj["reference_joint_name"] == "root" and obj["joints"] == 16
    line = _error_line(_run(runner, "--positions", inp, "--frames", "500", "--reference-joint", "nose", "--force"))
    assert "nose" in line and "walk.csv" in line
    line = _error_line(_run(runner, "--positions", inp, "--frames", "500", "--bvh", tmp_path / "x.bvh"))
    assert "--bvh" in line


def test_bad_positions_csv(runner, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("1,2,3,4\n5,6,7,8\n")
    line = _error_line(_run(runner, "--positions", bad, "--frames", "50"))
    assert "bad.csv" in line and "3 per joint" in line
    short = tmp_path / "short.csv"
    np.savetxt(short, np.zeros((5, 6)), delimiter=",")
    line = _error_line(_run(runner, "--positions", short, "--frames", "50"))
    assert "short.csv" in line and "frame" in line


@pytest.mark.parametrize(
    "lineno, new, words",
    [
        (10, "lfoo 1 2 3", "07_01.amc line 10"),
        (27, "rtibia abc", "07_01.amc line 27"),
    ],
)
def test_malformed_amc_names_file_and_line(runner, walk_dir, lineno, new, words):
    p = walk_dir / "07_01.amc"
    lines = p.read_text().split("\n")
    lines[lineno - 1] = new
    p.write_text("\n".join(lines))
    line = _error_line(_run(runner, p, "--frames", "400"))
    assert words in line
    assert not (walk_dir / "07_01.synth.amc").exists()


def test_malformed_asf_names_file_and_line(runner, walk_dir):
    p = walk_dir / "07.asf"
    lines = p.read_text().split("\n")
    idx = [i for i, ln in enumerate(lines) if ln.strip().startswith("length")][1]  # a bone's, not :units
    lines[idx] = "     length abc"
    p.write_text("\n".join(lines))
    line = _error_line(_run(runner, walk_dir / "07_01.amc", "--frames", "400"))
    assert f"07.asf line {idx + 1}" in line
    assert not (walk_dir / "07_01.synth.amc").exists()


def test_too_few_frames(runner, walk_dir):
    p = walk_dir / "07_01.amc"
    text = p.read_text().split("\n")
    # header (3 lines) + 10 frames of 30 lines each
    p.write_text("\n".join(text[: 3 + 10 * 30]) + "\n")
    line = _error_line(_run(runner, p, "--frames", "400"))
    assert "07_01.amc" in line and "10 frame" in line
    assert not (walk_dir / "07_01.synth.amc").exists()


def test_existing_output_needs_force(runner, walk_dir):
    out = walk_dir / "07_01.synth.amc"
    out.write_text("keep me")
    line = _error_line(_run(runner, walk_dir / "07_01.amc", "--frames", "330"))
    assert "exists" in line and "--force" in line
    assert out.read_text() == "keep me"
    r = _run(runner, walk_dir / "07_01.amc", "--frames", "330", "--force", "-q")
    assert r.exit_code == 0, r.output
    assert out.read_text() != "keep me"


def test_output_equal_to_input_is_refused(runner, walk_dir):
    p = walk_dir / "07_01.amc"
    before = p.read_bytes()
    line = _error_line(_run(runner, p, "-o", p, "--frames", "330", "--force"))
    assert "input" in line
    assert p.read_bytes() == before


def test_other_bad_arguments(runner, walk_dir, tmp_path):
    amc = walk_dir / "07_01.amc"
    assert "no such file" in _error_line(_run(runner, tmp_path / "nope.amc", "--frames", "400"))
    assert "--start" in _error_line(_run(runner, amc, "--frames", "400", "--start", "400"))
    assert "--frames" in _error_line(_run(runner, amc, "--frames", "100"))
    assert ".amc" in _error_line(_run(runner, amc, "-o", tmp_path / "x.txt", "--frames", "400"))
    assert "--size" in _error_line(_run(runner, amc, "--frames", "400", "--render", tmp_path / "r.gif",
                                        "--size", "big"))  # fmt: skip
    assert not list(tmp_path.glob("r.gif*")) and not (walk_dir / "07_01.synth.amc").exists()


def test_cli_defaults_match_the_pipeline():
    from chaosynth.cli.mocap import MOCAP_MODEL, MOCAP_STANDARDIZE
    from chaosynth.mocap.pipeline import MOCAP_PARAMS

    for key, value in MOCAP_MODEL.items():
        assert getattr(MOCAP_PARAMS, key) == value, key
    assert MOCAP_PARAMS.standardize == MOCAP_STANDARDIZE
    from chaosynth.cli.mocap import command
    from chaosynth.mocap.pipeline import DEFAULT_LIMITS

    assert next(p for p in command.params if p.name == "limits").default == DEFAULT_LIMITS


def _frame_blocks(path):
    """Frame number -> the tokens of its bone lines, as written in the file."""
    blocks, cur = {}, None
    for line in path.read_text().replace("\r\n", "\n").split("\n"):
        s = line.strip()
        if s.isdigit():
            cur = blocks.setdefault(int(s), [])
        elif cur is not None and s and not s.startswith("#"):
            cur.append(s.split())
    return blocks


@pytest.mark.slow
@pytest.mark.parametrize("trial", ["02_01", "07_01", "07_02", "07_09"])
def test_recording_is_kept_verbatim_on_every_shared_walk(runner, shared_data, tmp_path, trial):
    """Default limits: the output's first T frames are the input's numbers, as written (same decimals)."""
    src = shared_data / "cmu-mocap-asf-amc"
    amc = src / f"{trial}.amc"
    out = tmp_path / "o.amc"
    r = _run(runner, amc, "--asf", src / f"{trial[:2]}.asf", "--frames", "700", "-o", out, "-q")
    assert r.exit_code == 0, r.output
    a, b = _frame_blocks(amc), _frame_blocks(out)
    assert len(b) == 700 and sorted(b) == list(range(1, 701))
    for n, tokens in a.items():
        assert b[n] == tokens, (trial, n)
    assert len(a) < 700 and b[len(a) + 1] != a[len(a)]


def test_asf_limits_change_the_recording(runner, walk_dir, tmp_path):
    out = tmp_path / "o.amc"
    r = _run(runner, walk_dir / "07_01.amc", "--frames", "330", "-o", out, "-q", "--limits", "asf")
    assert r.exit_code == 0, r.output
    a, b = _frame_blocks(walk_dir / "07_01.amc"), _frame_blocks(out)
    assert sum(a[n] != b[n] for n in a) > 100  # clamped: documented as "clamps the recording too"


def test_motionless_amc_says_no_channel_moves(runner, walk_dir):
    p = walk_dir / "07_01.amc"
    lines = p.read_text().split("\n")
    first = lines[3:33]
    p.write_text("\n".join(lines[:3] + [ln if k else str(f + 1) for f in range(80)
                                         for k, ln in enumerate(first)]) + "\n")  # fmt: skip
    line = _error_line(_run(runner, p, "--frames", "100", "-q"))
    assert "no channel moves" in line, line
    assert not (walk_dir / "07_01.synth.amc").exists()


def test_nan_in_asf_is_reported_at_reading(runner, walk_dir):
    p = walk_dir / "07.asf"
    lines = p.read_text().split("\n")
    idx = next(i for i, ln in enumerate(lines) if ln.strip().startswith("direction"))
    lines[idx] = "     direction 0 nan 0"
    p.write_text("\n".join(lines))
    line = _error_line(_run(runner, walk_dir / "07_01.amc", "--frames", "400"))
    assert line.startswith(f"Error: 07.asf line {idx + 1}: direction 'nan' is not a finite number"), line
