"""chaosynth.presets is the one home of the defaults: the commands, evaluate, the library and
configs/default.toml agree with it."""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth import presets
from chaosynth.cli.main import main

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "default.toml"
#: Model options default.toml leaves out on purpose (with the reason in the file).
NOT_IN_TOML = {"series": {"neighbours", "bandwidth"}}
#: Model options the TOML writes out for every command (the ones a command may change).
WRITTEN = set(presets.MODEL_DEFAULTS) - {"method"}


def _command(name: str) -> click.Command:
    import importlib

    return importlib.import_module(f"chaosynth.cli.{name}").command


def _click_defaults(cmd: click.Command) -> dict:
    ctx = click.Context(cmd)
    return {p.name: p.get_default(ctx) for p in cmd.params if isinstance(p, click.Option) and p.name}


@pytest.mark.parametrize("name", ["texture", "batch", "mocap", "series"])
def test_click_options_read_the_presets(name):
    got = _click_defaults(_command(name))
    want = presets.command_defaults(name)
    assert {k: got[k] for k in want} == want


def test_library_params_are_the_command_presets():
    from chaosynth.cli.options import predict_params
    from chaosynth.mocap.pipeline import MOCAP_PARAMS
    from chaosynth.params import PredictParams

    assert MOCAP_PARAMS is presets.MOCAP_PARAMS
    mocap = presets.command_defaults("mocap")
    assert predict_params(mocap, standardize=mocap["standardize"]) == presets.MOCAP_PARAMS
    texture = presets.command_defaults("texture")
    assert predict_params(texture, standardize=presets.TEXTURE_STANDARDIZE) == presets.TEXTURE_PARAMS
    assert predict_params(presets.command_defaults("series")) == presets.SERIES_PARAMS
    # the paper's settings are PredictParams' own defaults
    assert PredictParams() == PredictParams(**presets.MODEL)
    # the coherent renderer proposes as many moments as the texture command's --neighbours
    assert presets.COHERENT_PARAMS.neighbours == presets.TEXTURE_MODEL["neighbours"]


def test_default_toml_is_the_presets():
    from chaosynth.cli.config import load_config

    tables = load_config(CONFIG)
    assert set(tables) == {"texture", "mocap", "series"}
    for name, table in tables.items():
        preset = presets.command_defaults(name)
        clicked = _click_defaults(_command(name))
        for key, value in table.items():
            assert value == preset.get(key, clicked[key]), (name, key)
        want = (WRITTEN | set(presets.COMMANDS[name])) - NOT_IN_TOML.get(name, set()) - {"patch", "overlap"}
        assert want <= set(table), (name, want - set(table))


def test_default_toml_changes_nothing(tmp_path):
    """Running with configs/default.toml gives the same bytes as running without it."""
    x = np.empty(400)  # the logistic map: long enough for the skill selection (the series default)
    x[0] = 0.3
    for i in range(1, x.size):
        x[i] = 3.9 * x[i - 1] * (1 - x[i - 1])
    src = tmp_path / "s.csv"
    np.savetxt(src, x[:, None], delimiter=",", header="x", comments="")
    runner = CliRunner()
    outs = []
    for i, pre in enumerate(([], ["--config", str(CONFIG)])):
        out = tmp_path / f"o{i}.csv"
        r = runner.invoke(main, [*pre, "series", str(src), "--steps", "40", "-o", str(out), "--json", "-q"])
        assert r.exit_code == 0, r.output
        summary = json.loads(r.stdout)
        outs.append((out.read_bytes(), summary["neighbours"], summary["bandwidth"], summary.get("selection")))
    assert outs[0] == outs[1]


def test_synthesize_texture_defaults_are_the_texture_command(tmp_path):
    from chaosynth.io.video import read_video, write_video
    from chaosynth.texture.pipeline import synthesize_texture

    rng = np.random.default_rng(3)
    t = np.arange(24)[:, None, None]
    yy, xx = np.mgrid[0:32, 0:32]
    frames = 128 + 60 * np.sin(0.5 * t + 0.3 * xx[None] + 0.2 * yy[None]) + rng.normal(0, 4, (24, 32, 32))
    frames = np.clip(np.rint(frames), 0, 255).astype(np.uint8)[..., None]
    src, out = tmp_path / "in.avi", tmp_path / "out.avi"
    write_video(src, frames, 10.0)
    r = CliRunner().invoke(main, ["texture", str(src), "--frames", "34", "-o", str(out), "--jobs", "1", "-q"])
    assert r.exit_code == 0, r.output
    cli_new = read_video(out).frames[24:]
    lib_new, stats = synthesize_texture(read_video(src).frames, 10)
    assert stats["method"] == presets.TEXTURE_METHOD
    assert np.array_equal(cli_new, lib_new)


def _readme_table() -> str:
    """README's "Model options" table, rendered from the presets."""
    names = ("texture", "mocap", "series")
    d = {n: presets.command_defaults(n) for n in names}
    fmt = {
        "local_linear": lambda v: "on" if v else "off",
        "consistent": lambda v: "consistent" if v else "free rows",
    }
    rows = ["| option | texture | mocap | series |", "|---|---|---|---|"]
    for key in ("method", "neighbours", "bandwidth", "kernel", "pull", "local_linear", "consistent"):
        cells = [fmt.get(key, str)(d[n][key]) for n in names]
        rows.append(f"| `--{key.replace('_', '-')}` | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def test_readme_lists_the_presets():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    assert _readme_table() in readme, _readme_table()
