"""The lazy top-level ``chaosynth`` namespace: light to import, every name at its stable home, each with an example."""

from __future__ import annotations

import ast
import importlib
import inspect
import json
import subprocess
import sys
from pathlib import Path

import pytest

import chaosynth

ROOT = Path(__file__).resolve().parents[1]

#: What ``import chaosynth`` must not pull in: the numerical stack, the media libraries, click.
HEAVY = ("numpy", "scipy", "matplotlib", "av", "cv2", "imageio", "PIL", "skimage", "click", "threadpoolctl")


def _modules_after(code: str) -> list[str]:
    """``sys.modules`` of a fresh interpreter after running ``code`` (this tree first on the path)."""
    script = f"import json, sys\n{code}\nprint(json.dumps(sorted(sys.modules)))"
    env_path = str(ROOT)
    res = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        check=True,
        env={"PYTHONPATH": env_path, "PATH": "/usr/bin:/bin"},
    )
    return json.loads(res.stdout)


def test_import_chaosynth_loads_no_submodule_and_nothing_heavy():
    loaded = _modules_after("import chaosynth")
    assert "chaosynth" in loaded
    assert [m for m in loaded if m.startswith("chaosynth.")] == []
    assert [m for m in loaded if m.split(".")[0] in HEAVY] == []


def test_a_name_loads_only_what_it_needs():
    loaded = _modules_after("import chaosynth\nchaosynth.presets\nchaosynth.InputError")
    assert {"chaosynth.presets", "chaosynth.errors"} <= set(loaded)
    assert [m for m in loaded if m.split(".")[0] in HEAVY] == []  # both are pure Python
    loaded = _modules_after("import chaosynth\nchaosynth.read_video")
    assert "numpy" in loaded and "chaosynth.io.video" in loaded
    assert "av" not in loaded and "matplotlib" not in loaded  # PyAV is imported when a file is opened


@pytest.mark.parametrize("name", chaosynth.__all__)
def test_every_name_is_the_object_at_its_stable_path(name):
    home = chaosynth._EXPORTS[name]
    module = importlib.import_module(home)
    expected = module if home == f"chaosynth.{name}" else getattr(module, name)
    assert getattr(chaosynth, name) is expected
    assert name in dir(chaosynth)


def test_the_library_functions_behind_the_commands_are_exported():
    from chaosynth.analysis import analyze_series, analyze_video
    from chaosynth.forecast import forecast_series

    assert chaosynth.forecast_series is forecast_series
    assert chaosynth.analyze_series is analyze_series and chaosynth.analyze_video is analyze_video


@pytest.mark.parametrize(
    "name, package",
    [
        *((n, "chaosynth.evaluation") for n in ("evaluate_video", "evaluate_motion", "evaluate_series")),
        *(
            (n, "chaosynth.mocap.formats")
            for n in ("read_asf", "read_amc", "write_amc", "read_bvh", "write_bvh", "write_bvh_like")
        ),
    ],
)
def test_moved_names_are_read_from_their_new_homes(name, package):
    """Not from the modules kept for old imports (``chaosynth.evaluate``, ``chaosynth.mocap.asf``, ...)."""
    home = chaosynth._EXPORTS[name]
    assert home == package or home.startswith(package + ".")
    assert getattr(chaosynth, name).__module__.startswith(package + ".")


def test_unknown_names_raise_attribute_error():
    with pytest.raises(AttributeError, match="has no attribute 'no_such_name'"):
        chaosynth.no_such_name  # noqa: B018
    assert not hasattr(chaosynth, "_private")
    # submodules still import as before
    from chaosynth import evaluate, io  # noqa: F401


def test_star_import_gives_the_namespace():
    ns: dict = {}
    exec("from chaosynth import *", ns)
    assert sorted(k for k in ns if k != "__builtins__") == sorted(chaosynth.__all__)


def test_type_checking_imports_match_the_exports():
    """The ``if TYPE_CHECKING:`` block (for editors and type checkers) names the same objects as ``_EXPORTS``."""
    tree = ast.parse((ROOT / "chaosynth" / "__init__.py").read_text(encoding="utf-8"))
    block = next(n for n in tree.body if isinstance(n, ast.If) and getattr(n.test, "id", "") == "TYPE_CHECKING")
    seen = {}
    for node in block.body:
        assert isinstance(node, ast.ImportFrom)
        for alias in node.names:
            assert alias.asname == alias.name, "re-export spelled `x as x`"
            home = f"{node.module}.{alias.name}" if node.module == "chaosynth" else node.module
            seen[alias.name] = home
    assert seen == chaosynth._EXPORTS


def _has_examples(obj) -> bool:
    return "Examples\n" in inspect.cleandoc(obj.__doc__ or "")


@pytest.mark.parametrize("name", [n for n in chaosynth.__all__ if inspect.isfunction(getattr(chaosynth, n))])
def test_every_exported_function_has_a_doctested_example(name):
    """In its own docstring (``tests/test_doctests.py`` runs them)."""
    assert _has_examples(getattr(chaosynth, name)), f"{name}: no Examples section"


def test_the_namespace_docstring_stays_short():
    """Its examples are about the namespace itself; each function's are in its own docstring."""
    examples = [line for line in chaosynth.__doc__.splitlines() if line.lstrip().startswith(">>> ")]
    assert len(examples) <= 4
    assert not any(f"{name}(" in line for line in examples for name in chaosynth.__all__)
