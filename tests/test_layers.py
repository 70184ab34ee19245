"""The layering of ARCHITECTURE.md, checked on the imports of every module (function-level ones too)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "chaosynth"

#: Modules that compute on arrays: no click, no command line, no file formats.
PURE = [
    "embedding",
    "predict",
    "neighbours.py",
    "texture",
    "metrics",
    "evaluate.py",
    "evaluation",
    "analysis.py",
    "presets.py",
    "params.py",
    "periodicity.py",
    "pixels.py",
] + [
    f"mocap/{m}.py"
    for m in (
        "motion",
        "cleanup",
        "gait",
        "quality",
        "skeleton",
        "kinematics",
        "rotations",
        "pipeline",
        "model",
        "limits",
        "contacts",
        "positions",
        "bvh_kinematics",
    )
]
#: The numerical core imports nothing of chaosynth above it.
CORE = ["embedding", "predict", "neighbours.py"]
CORE_MAY_IMPORT = (
    "chaosynth.embedding",
    "chaosynth.predict",
    "chaosynth.neighbours",
    "chaosynth.errors",
    "chaosynth.validation",
    "chaosynth.presets",
    "chaosynth.params",
    "chaosynth.periodicity",
)


def _files(entries):
    for e in entries:
        p = PKG / e
        yield from sorted(p.rglob("*.py")) if p.is_dir() else [p]


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module)
            if node.module.startswith("chaosynth"):  # ``from chaosynth.cli import mocap`` imports a module too
                out.update(f"{node.module}.{a.name}" for a in node.names)
    return out


def _under(name: str, prefixes) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


@pytest.mark.parametrize("path", list(_files(PURE)), ids=lambda p: str(p.relative_to(PKG)))
def test_pure_modules_have_no_click_and_no_io(path):
    bad = {m for m in _imports(path) if _under(m, ("click", "chaosynth.cli", "chaosynth.io"))}
    assert not bad, f"{path.relative_to(PKG)} imports {sorted(bad)}"


@pytest.mark.parametrize("path", list(_files(CORE)), ids=lambda p: str(p.relative_to(PKG)))
def test_core_imports_only_the_core_and_the_ground_floor(path):
    ours = {m for m in _imports(path) if _under(m, ("chaosynth",)) and m != "chaosynth"}
    bad = {m for m in ours if not _under(m, CORE_MAY_IMPORT)}
    assert not bad, f"{path.relative_to(PKG)} imports {sorted(bad)}"


def _commands() -> tuple[str, ...]:
    from chaosynth.cli.main import COMMANDS

    return COMMANDS


@pytest.mark.parametrize("command", _commands())
def test_commands_do_not_import_each_other(command):
    """A command module imports shared CLI code (options, common), never another command's module."""
    path = PKG / "cli" / f"{command}.py"
    assert path.is_file(), f"command {command} has no module cli/{command}.py"
    others = {f"chaosynth.cli.{c}" for c in _commands() if c != command}
    bad = {m for m in _imports(path) if _under(m, others)}
    assert not bad, (
        f"cli/{command}.py imports the command module(s) {sorted(bad)}; move what they share to cli/common.py"
    )


def test_the_command_check_sees_an_import_of_another_command(tmp_path):
    """The check above can fail: an import of another command, at module or function level, is found."""
    f = tmp_path / "cmd.py"
    f.write_text("def f():\n    from chaosynth.cli.series import load_for_model\n")
    assert _under("chaosynth.cli.series", {"chaosynth.cli.series"})
    assert "chaosynth.cli.series" in _imports(f)
    f.write_text("from chaosynth.cli import mocap\n")
    assert "chaosynth.cli.mocap" in _imports(f)
