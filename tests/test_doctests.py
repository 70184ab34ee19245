"""The numpydoc ``Examples`` of the public namespace run as doctests (``make test`` collects this file).

The modules are those that define the functions of ``chaosynth.__all__``, the namespace itself,
:mod:`chaosynth.presets` and the few others whose docstrings carry examples; each must hold at
least one.  They run from the repository root (the motion-capture examples read ``samples/``).
"""

from __future__ import annotations

import doctest
import importlib
import inspect
from pathlib import Path

import pytest

import chaosynth

ROOT = Path(__file__).resolve().parents[1]
OTHERS = ["chaosynth.presets", "chaosynth.pixels", "chaosynth.periodicity", "chaosynth.texture.extend"]


def _modules() -> list[str]:
    homes = {"chaosynth", *OTHERS}
    for name in chaosynth.__all__:
        obj = getattr(chaosynth, name)
        if inspect.isfunction(obj):
            homes.add(obj.__module__)
    return sorted(homes)


@pytest.mark.parametrize("module_name", _modules())
def test_examples(module_name, monkeypatch):
    monkeypatch.chdir(ROOT)
    module = importlib.import_module(module_name)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    report: list[str] = []
    for test in doctest.DocTestFinder(exclude_empty=True).find(module, module_name):
        runner.run(test, out=report.append)
    failed, attempted = runner.summarize(verbose=False)
    assert attempted > 0, f"{module_name}: no examples"
    assert failed == 0, "".join(report)
