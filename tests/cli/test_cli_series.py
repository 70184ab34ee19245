"""analyze and series through the CLI: outputs, JSON, and one-line errors for bad input."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main
from signals import paper_signals


@pytest.fixture
def runner():
    return CliRunner()


@pytest.fixture
def sine_csv(tmp_path):
    s = paper_signals()["sine"][:200]
    p = tmp_path / "sine.csv"
    np.savetxt(p, s, delimiter=",", header="a,b", comments="")
    return p


@pytest.mark.slow  # the Santa Fe laser with the skill selection: 9 s
def test_analyze_json_is_one_object(runner, samples):
    r = runner.invoke(main, ["analyze", str(samples / "laser.dat"), "--json"])
    assert r.exit_code == 0, r.output
    obj = json.loads(r.stdout)
    ch = obj["channels"][0]
    assert ch["name"] == "x0" and 1 <= ch["lag"] <= 4 and 3 <= ch["dim"] <= 6
    assert ch["lag_rule"] == "first-minimum"


def test_analyze_table_and_plot(runner, sine_csv, tmp_path):
    png = tmp_path / "a.png"
    r = runner.invoke(main, ["analyze", str(sine_csv), "--plot", str(png)])
    assert r.exit_code == 0, r.output
    assert "first-minimum" in r.stdout and png.stat().st_size > 10_000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_series_writes_input_then_forecast(runner, sine_csv, tmp_path):
    out = tmp_path / "out.csv"
    r = runner.invoke(main, ["series", str(sine_csv), "--steps", "50", "-o", str(out), "--json", "--local-linear"])
    assert r.exit_code == 0, r.output
    lines = out.read_text().splitlines()
    assert lines[0] == "a,b" and len(lines) == 1 + 250
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    np.testing.assert_allclose(data[:200], paper_signals()["sine"][:200], atol=1e-9)
    assert np.abs(data[200:] - paper_signals()["sine"][200:250]).max() < 0.05
    assert json.loads(r.stdout)["steps"] == 50


def test_series_npy_and_univariate_and_lag_lists(runner, tmp_path):
    x = paper_signals()["triangle"][:200]
    inp = tmp_path / "tri.npy"
    np.save(inp, x)
    out = tmp_path / "out.npy"
    r = runner.invoke(
        main, ["series", str(inp), "--steps", "20", "-o", str(out), "--univariate", "--lag", "3,4", "--dim", "3"]
    )
    assert r.exit_code == 0, r.output
    assert np.load(out).shape == (220, 2)


def test_existing_output_refused_without_force(runner, sine_csv, tmp_path):
    out = tmp_path / "out.csv"
    out.write_text("keep me")
    r = runner.invoke(main, ["series", str(sine_csv), "--steps", "5", "-o", str(out)])
    assert r.exit_code == 1 and "exists" in r.output and "--force" in r.output
    assert out.read_text() == "keep me"
    r = runner.invoke(main, ["series", str(sine_csv), "--steps", "5", "-o", str(out), "--force"])
    assert r.exit_code == 0


def test_output_equal_to_input_is_refused(runner, sine_csv):
    before = sine_csv.read_bytes()
    r = runner.invoke(main, ["series", str(sine_csv), "--steps", "5", "-o", str(sine_csv), "--force"])
    assert r.exit_code == 1 and "input" in r.output
    assert sine_csv.read_bytes() == before


@pytest.mark.parametrize(
    "content,expect",
    [
        ("a,b\n1,2\n3,nan\n4,5\n", "NaN"),
        ("a,b\n1,2\n", "at least"),
        ("a,b\n" + "".join(f"{i},7\n" for i in range(3)), "at least"),
        ("a,b\n1,2\n3,hello\n", "not a number"),
        ("a,b\n" + "".join("5,7\n" for _ in range(30)), "constant"),
    ],
)
def test_bad_inputs_give_one_line_errors(runner, tmp_path, content, expect):
    inp = tmp_path / "bad.csv"
    inp.write_text(content)
    out = tmp_path / "out.csv"
    for args in (["series", str(inp), "--steps", "3", "-o", str(out)], ["analyze", str(inp)]):
        r = runner.invoke(main, args)
        assert r.exit_code == 1, r.output
        assert expect in r.output and r.output.startswith("Error: ")
        assert len(r.output.strip().splitlines()) == 1
        assert "Traceback" not in r.output
    assert not out.exists()


def test_missing_file_and_bad_usage(runner, tmp_path):
    r = runner.invoke(main, ["series", str(tmp_path / "nope.csv"), "--steps", "3", "-o", str(tmp_path / "o.csv")])
    assert r.exit_code == 1 and "no such file" in r.output
    r = runner.invoke(main, ["series", str(tmp_path / "nope.csv"), "-o", "x.csv"])
    assert r.exit_code == 2  # --steps missing


def test_constant_channel_among_others_is_carried(runner, tmp_path):
    s = paper_signals()["sine"][:200]
    x = np.column_stack([s, np.full(200, 3.0)])
    inp = tmp_path / "c.csv"
    np.savetxt(inp, x, delimiter=",")
    out = tmp_path / "o.csv"
    r = runner.invoke(main, ["series", str(inp), "--steps", "10", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert np.all(np.loadtxt(out, delimiter=",")[200:, 2] == 3.0)


def test_config_file_sets_defaults_and_flags_win(runner, sine_csv, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[series]\nsteps = 7\nneighbours = 3\n")
    out = tmp_path / "o.csv"
    r = runner.invoke(main, ["--config", str(cfg), "series", str(sine_csv), "-o", str(out), "--json"])
    assert r.exit_code == 0, r.output
    obj = json.loads(r.stdout)
    assert obj["steps"] == 7 and obj["neighbours"] == 3
    r = runner.invoke(
        main, ["--config", str(cfg), "series", str(sine_csv), "-o", str(out), "--json", "--force", "--steps", "4"]
    )
    assert json.loads(r.stdout)["steps"] == 4


def test_series_select_skill_reports_both_choices(runner, tmp_path):
    from signals import lorenz_x

    x = lorenz_x(800)
    inp = tmp_path / "lorenz.csv"
    np.savetxt(inp, x[:, None], delimiter=",", header="x", comments="")
    out = tmp_path / "out.csv"
    r = runner.invoke(main, ["series", str(inp), "--steps", "10", "-o", str(out), "--json"])  # default: skill
    assert r.exit_code == 0, r.output
    obj = json.loads(r.stdout)
    sel = obj["selection"]
    assert obj["select"] == "skill" and sel["method"] == "skill"
    assert sel["skill"]["score"] <= sel["mi_fnn"]["score"]
    assert obj["channels"][0]["lag"] == sel["skill"]["lags"][0] and obj["channels"][0]["dim"] == sel["skill"]["dims"][0]
    assert "held-out error" in r.stderr
    assert obj["neighbours"] == sel["skill"]["neighbours"] and obj["bandwidth"] == sel["skill"]["bandwidth"]
    # the MI/FNN choice on request, reported as such
    r = runner.invoke(
        main, ["series", str(inp), "--steps", "10", "-o", str(out), "--force", "--json", "--select", "mi-fnn"]
    )
    obj = json.loads(r.stdout)
    assert obj["select"] == "mi-fnn" and "selection" not in obj
    assert obj["channels"][0]["lag"] == sel["mi_fnn"]["lags"][0]
    # a given --neighbours is kept (skill then chooses lag and dimension only)
    r = runner.invoke(main, ["series", str(inp), "--steps", "10", "-o", str(out), "--force", "--json", "-k", "5"])
    obj = json.loads(r.stdout)
    assert obj["select"] == "skill" and obj["neighbours"] == 5 and obj["selection"]["skill"]["neighbours"] == 5
    # --lag given: the default falls back to MI/FNN for the rest
    r = runner.invoke(main, ["series", str(inp), "--steps", "10", "-o", str(out), "--force", "--json", "--lag", "4"])
    obj = json.loads(r.stdout)
    assert obj["select"] == "mi-fnn" and obj["channels"][0]["lag"] == 4


@pytest.mark.slow  # the Santa Fe laser, twice with the skill selection: 15 s
def test_analyze_select_skill_table_and_json(runner, samples):
    r = runner.invoke(main, ["analyze", str(samples / "laser.dat")])  # default: skill
    assert r.exit_code == 0, r.output
    assert "skill lag" in r.stdout and "by MI+FNN" in r.stdout and "by skill" in r.stdout
    r = runner.invoke(main, ["analyze", str(samples / "laser.dat"), "--select", "skill", "--json"])
    obj = json.loads(r.stdout)
    ch = obj["channels"][0]
    assert (
        ch["skill_lag"] == obj["selection"]["skill"]["lags"][0] and ch["lag"] == obj["selection"]["mi_fnn"]["lags"][0]
    )


@pytest.mark.parametrize(
    "args, expect",
    [
        (["--select", "skill", "--lag", "3"], "do not also give --lag"),
        (["--select", "skill", "--method", "last"], "needs --method kernel"),
    ],
)
def test_select_option_errors(runner, sine_csv, tmp_path, args, expect):
    r = runner.invoke(main, ["series", str(sine_csv), "--steps", "5", "-o", str(tmp_path / "o.csv"), *args])
    assert r.exit_code == 1 and expect in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_analyze_video_refuses_skill(runner, samples):
    r = runner.invoke(main, ["analyze", str(samples / "tree.avi"), "--select", "skill"])
    assert r.exit_code == 1 and "is for series" in r.stderr
