"""chaosynth.forecast: the library function behind ``chaosynth series`` (the CLI writes exactly what it returns)."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from chaosynth import presets
from chaosynth.cli.main import main
from chaosynth.errors import ParameterError
from chaosynth.forecast import default_select, forecast_series
from chaosynth.io.series import read_series
from chaosynth.params import PredictParams
from signals import paper_signals


@pytest.fixture
def sine():
    return paper_signals()["sine"][:200]


@pytest.mark.parametrize("select", ["mi-fnn", "skill"])
def test_the_cli_writes_the_library_forecast_and_summary(sine, tmp_path, select):
    src, out = tmp_path / "s.csv", tmp_path / "o.csv"
    np.savetxt(src, sine, delimiter=",", header="a,b", comments="")
    r = CliRunner().invoke(main, ["series", str(src), "-n", "12", "-o", str(out), "--select", select, "--json"])
    assert r.exit_code == 0, r.output
    cli = json.loads(r.stdout)
    new, summary = forecast_series(sine, 12, select=select, names=["a", "b"])
    written = read_series(out).values
    np.testing.assert_allclose(written[:200], sine, rtol=1e-6)
    np.testing.assert_allclose(written[200:], new, rtol=1e-6, atol=1e-9)
    assert {k: v for k, v in cli.items() if k not in ("input", "output", "seconds")} == json.loads(json.dumps(summary))
    assert summary["select"] == select and ("selection" in summary) == (select == "skill")


def test_defaults_are_the_series_presets(sine):
    new, summary = forecast_series(sine, 5)
    assert summary["select"] == default_select(presets.SERIES_PARAMS, len(sine)) == "skill"
    assert summary["channels"][0]["name"] == "x0" and new.shape == (5, sine.shape[1])
    # a baseline has no embedding: the summary names the method only
    new, summary = forecast_series(sine, 3, params=PredictParams(method="last"))
    assert summary == {"rows_in": 200, "steps": 3, "method": "last"}
    np.testing.assert_array_equal(new, np.repeat(sine[-1:], 3, axis=0))


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"steps": 0}, "steps"),
        ({"select": "best"}, "select must be"),
        ({"select": "skill", "params": PredictParams(method="last")}, "needs the kernel"),
        ({"select": "skill", "params": PredictParams(lags=(2, 2))}, "do not also fix"),
        ({"names": ["only"]}, "1 name"),
    ],
)
def test_bad_arguments_raise_parameter_error(sine, kw, match):
    kw = {"steps": 4, **kw}
    with pytest.raises(ParameterError, match=match):
        forecast_series(sine, **kw)
