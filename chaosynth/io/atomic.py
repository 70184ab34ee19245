"""Safe output: write to a temporary sibling, then rename over the target.

An existing output is refused unless ``force``; the input is never the output.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterator

from chaosynth.errors import InputError


def check_output(output: str | os.PathLike, *, force: bool = False, inputs=()) -> Path:
    """Validate an output path before any work is done.

    Raises
    ------
    InputError
        If ``output`` exists and ``force`` is false, if it is one of ``inputs``,
        or if its folder does not exist.
    """
    out = Path(output)
    for inp in inputs:
        if inp is None:
            continue
        try:
            same = out.exists() and Path(inp).exists() and os.path.samefile(out, inp)
        except OSError:
            same = False
        if same or out.resolve() == Path(inp).resolve():
            raise InputError(f"output {out} is the input file; choose another output path")
    if out.exists() and not force:
        raise InputError(f"output {out} exists; pass --force to overwrite it")
    parent = out.resolve().parent
    if not parent.is_dir():
        raise InputError(f"output folder {parent} does not exist")
    return out


@contextlib.contextmanager
def atomic_path(output: str | os.PathLike, *, directory: bool = False) -> Iterator[Path]:
    """Yield a temporary path next to ``output``; rename it to ``output`` on success.

    The temporary name keeps the suffix of ``output`` so that writers choosing a
    format by extension still work.  On error the temporary file is removed and
    ``output`` is untouched.
    """
    out = Path(output)
    parent = out.resolve().parent
    if directory:
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=parent))
    else:
        fd, name = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=f".tmp{out.suffix}", dir=parent)
        os.close(fd)
        tmp = Path(name)
    try:
        yield tmp
        # mkstemp/mkdtemp create owner-only files; give the output the usual
        # permissions (0666 / 0777 less the umask), like any newly written file.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, (0o777 if directory or tmp.is_dir() else 0o666) & ~umask)
        if directory and out.is_dir():
            shutil.rmtree(out)
        os.replace(tmp, out)
    except BaseException:
        if tmp.is_dir():
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        raise
