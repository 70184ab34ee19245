import os

import pytest

from chaosynth.errors import InputError
from chaosynth.io.atomic import atomic_path, check_output


def test_output_gets_normal_permissions(tmp_path):
    out = tmp_path / "a.txt"
    with atomic_path(out) as tmp:
        tmp.write_text("x")
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


def test_failure_leaves_existing_output_untouched(tmp_path):
    out = tmp_path / "a.txt"
    out.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(out) as tmp:
            tmp.write_text("new")
            raise RuntimeError("boom")
    assert out.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_check_output_rules(tmp_path):
    inp = tmp_path / "in.csv"
    inp.write_text("1")
    with pytest.raises(InputError, match="input"):
        check_output(inp, force=True, inputs=[inp])
    with pytest.raises(InputError, match="--force"):
        check_output(inp, force=False)
    with pytest.raises(InputError, match="does not exist"):
        check_output(tmp_path / "no" / "x.csv")
