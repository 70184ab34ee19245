"""Safe output: write to a temporary sibling, then rename it onto the target.

The rules that keep a user's files safe:

* the output is never an input, and never a folder holding an input (after
  resolving symbolic links; hard links are caught with ``samefile``);
* the output is never the current folder or one holding it (``-o .``);
* a single-file output only ever replaces a regular file;
* a folder output (PNG frames, an evaluate report) only ever replaces a folder
  chaosynth wrote itself -- one holding the :data:`MARKER` file and nothing but
  the entries listed in it -- or an empty folder.  Every folder chaosynth
  writes gets the marker;
* inside a command (:func:`command_scope`), an output checked without
  ``force`` is never replaced by the final rename, even if another process
  created it in the meantime (``renameat2(RENAME_NOREPLACE)``, else
  ``link`` + ``unlink``).
"""

from __future__ import annotations

import contextlib
import contextvars
import ctypes
import errno
import os
import shutil
import stat
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Literal

from chaosynth.errors import InputError

MARKER = ".chaosynth-output"
_MARKER_HEAD = "# written by chaosynth:"

# Outputs checked without --force during the current CLI command (absolute paths).
_NO_REPLACE: contextvars.ContextVar[set | None] = contextvars.ContextVar("chaosynth_no_replace", default=None)


@contextlib.contextmanager
def command_scope() -> Iterator[None]:
    """Scope of one CLI command: outputs checked without ``force`` are never replaced.

    Outside a scope (library calls), :func:`atomic_path` replaces an existing
    file output as before; folders follow the marker rule everywhere.
    """
    token = _NO_REPLACE.set(set())
    try:
        yield
    finally:
        _NO_REPLACE.reset(token)


def _absolute(output: str | os.PathLike) -> Path:
    """``output`` made absolute through its (resolved) parent, keeping a final link as a link."""
    out = Path(output)
    if out.name in ("", ".", ".."):
        resolved = out.resolve()
        cwd = Path.cwd().resolve()
        if resolved == cwd or resolved in cwd.parents:
            raise InputError(f"output {os.fspath(output)}: is the current folder or holds it; choose a new output path")
        raise InputError(f"output {os.fspath(output)}: give a file or folder name, not {out.name or '.'!r}")
    return out.parent.resolve() / out.name


def _entries(folder: Path) -> set[str]:
    """Relative paths of everything under ``folder`` (folders included), without the marker."""
    out = set()
    for root, dirs, files in os.walk(folder):
        rel = Path(root).relative_to(folder)
        for name in dirs + files:
            out.add((rel / name).as_posix())
    out.discard(MARKER)
    return out


def _write_marker(folder: Path) -> None:
    from chaosynth import __version__

    names = sorted(_entries(folder))
    text = (
        f"{_MARKER_HEAD} chaosynth {__version__}. `--force` may replace this folder while it holds nothing but "
        "the entries below.\n" + "".join(n + "\n" for n in names)
    )
    (folder / MARKER).write_text(text, encoding="utf-8")


def folder_problem(folder: Path) -> str | None:
    """Why ``folder`` may not be replaced, or None when it is empty or chaosynth's own output."""
    try:
        if folder.is_symlink():
            return "is a symbolic link to a folder; chaosynth replaces only a folder it wrote itself"
        with os.scandir(folder) as it:
            if next(it, None) is None:
                return None
        marker = folder / MARKER
        st = os.lstat(marker)
        if not stat.S_ISREG(st.st_mode) or st.st_size > 64 * 1024 * 1024:
            raise FileNotFoundError
        lines = marker.read_text(encoding="utf-8").splitlines()
    except (FileNotFoundError, NotADirectoryError, UnicodeDecodeError):
        return (
            f"is a folder chaosynth did not write (no {MARKER} file in it); --force replaces only "
            "chaosynth's own output folders: choose a new or empty folder"
        )
    except OSError as exc:
        return f"cannot be inspected ({exc.strerror or exc})"
    if not lines or not lines[0].startswith(_MARKER_HEAD):
        return f"has a {MARKER} file chaosynth did not write; refusing to replace it"
    extra = sorted(_entries(folder) - set(lines[1:]))
    if extra:
        more = f" and {len(extra) - 1} more" if len(extra) > 1 else ""
        return (
            f"holds {extra[0]!r}{more}, which chaosynth did not write; refusing to replace it "
            "(move those files out, or choose another output)"
        )
    return None


def _within(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def check_output(
    output: str | os.PathLike,
    *,
    force: bool = False,
    inputs: Iterable[str | os.PathLike | None] = (),
    directory: bool = False,
) -> Path:
    """Validate an output path before any work is done.

    Parameters
    ----------
    output : path
        The file (or, with ``directory``, the folder) to be written.
    force : bool
        Allow replacing an existing output of the same kind (see the module rules).
    inputs : iterable of paths
        The command's inputs (None entries are ignored).
    directory : bool
        The output is a folder (PNG frames, a report).

    Returns
    -------
    Path
        ``output`` as given.

    Raises
    ------
    InputError
        If the output is or holds an input, is the current folder, exists and
        ``force`` is false, exists and may not be replaced (a folder chaosynth
        did not write, a folder in place of a file, not a regular file), or
        its folder does not exist.
    """
    out = Path(output)
    target = _absolute(out)
    real = target.resolve()
    cwd = Path.cwd().resolve()
    if real == cwd or real in cwd.parents:
        raise InputError(f"output {out}: is the current folder or holds it; choose a new output path")
    for inp in inputs:
        if inp is None:
            continue
        rin = Path(inp).resolve()
        try:
            same = os.path.exists(target) and os.path.exists(inp) and os.path.samefile(target, inp)
        except OSError:
            same = False
        if same or real == rin:
            raise InputError(f"output {out} is the input {inp}; choose another output path")
        if real in rin.parents:
            raise InputError(f"output {out} holds the input {inp}; choose another output path")
        if os.path.isdir(rin) and rin in real.parents:
            raise InputError(f"output {out} is inside the input folder {inp}; choose another output path")
    parent = target.parent
    if not parent.is_dir():
        raise InputError(f"output folder {parent} does not exist")
    if os.path.lexists(target):
        problem = _replace_problem(target, directory)
        if problem:
            raise InputError(f"output {out} {problem}")
        if not force:
            raise InputError(f"output {out} exists; pass --force to overwrite it")
    claimed = _NO_REPLACE.get()
    if claimed is not None and not force:
        claimed.add(target)
    return out


def _replace_problem(target: Path, directory: bool) -> str | None:
    """Why the existing ``target`` may not be replaced by an output of this kind (None: it may)."""
    try:
        st = os.stat(target)
    except OSError:
        st = None  # a dangling link: replacing it loses nothing
    if directory:
        if target.is_symlink():
            return "is a symbolic link; chaosynth replaces only a folder it wrote itself"
        if st is None or not stat.S_ISDIR(st.st_mode):
            return "exists and is not a folder; chaosynth will not replace a file with a folder of frames"
        return folder_problem(target)
    if st is None:
        return None
    if stat.S_ISDIR(st.st_mode):
        return "is a folder; chaosynth replaces only a regular file with a single-file output"
    if not stat.S_ISREG(st.st_mode):
        return "is not a regular file; chaosynth replaces only a regular file"
    return None


# --------------------------------------------------------------------------- renaming

_AT_FDCWD = -100
_RENAME_NOREPLACE = 1
_renameat2_fn: Callable[..., Any] | Literal[False] | None = None  # None: not looked up yet; False: absent


def _renameat2() -> Callable[..., Any] | None:
    global _renameat2_fn
    if _renameat2_fn is None:
        try:
            fn = ctypes.CDLL(None, use_errno=True).renameat2
            fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
            fn.restype = ctypes.c_int
            _renameat2_fn = fn
        except (AttributeError, OSError):
            _renameat2_fn = False
    return _renameat2_fn or None


def rename_noreplace(src: Path, dst: Path) -> None:
    """Rename ``src`` to ``dst``; ``FileExistsError`` if ``dst`` exists, atomically where possible."""
    fn = _renameat2()
    if fn is not None:
        if fn(_AT_FDCWD, os.fsencode(src), _AT_FDCWD, os.fsencode(dst), _RENAME_NOREPLACE) == 0:
            return
        err = ctypes.get_errno()
        if err == errno.EEXIST:
            raise FileExistsError(err, os.strerror(err), str(dst))
        if err not in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOTSUP):
            raise OSError(err, os.strerror(err), str(dst))
    if os.path.isdir(src) and not os.path.islink(src):
        # No atomic no-replace for folders here; rename(2) itself refuses a non-empty folder.
        if os.path.lexists(dst):
            raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), str(dst))
        os.rename(src, dst)
        return
    try:
        os.link(src, dst, follow_symlinks=False)
    except FileExistsError:
        raise
    except OSError:  # no hard links on this filesystem
        if os.path.lexists(dst):
            raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), str(dst)) from None
        os.rename(src, dst)
        return
    os.unlink(src)


def _replace_folder(tmp: Path, out: Path) -> None:
    """Put the finished folder ``tmp`` in place of the existing (checked) folder ``out``."""
    aside = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
    moved = False
    try:
        os.rename(out, aside)  # onto the empty ``aside``
        moved = True
        os.rename(tmp, out)
    except BaseException:
        if moved:
            with contextlib.suppress(OSError):
                os.rename(aside, out)
        with contextlib.suppress(OSError):
            os.rmdir(aside)
        raise
    shutil.rmtree(aside, ignore_errors=True)


_CRITICAL: list[int] = []  # depth of the final-rename sections now running
_HELD: list[int] = []  # signals that arrived during one


def in_final_rename() -> bool:
    """True while an output is being renamed into place (a signal handler should wait: :func:`hold_signal`)."""
    return bool(_CRITICAL)


def hold_signal(signum: int) -> None:
    """Record ``signum`` to be raised again once the rename in progress is done."""
    _HELD.append(int(signum))


@contextlib.contextmanager
def _critical() -> Iterator[None]:
    """The final rename(s): a CLI signal handler holds its signal until they are done (complete or absent)."""
    _CRITICAL.append(1)
    try:
        yield
    finally:
        _CRITICAL.pop()
        if not _CRITICAL and _HELD:
            import signal

            signum = _HELD[0]
            _HELD.clear()
            signal.raise_signal(signum)  # now handled as usual


def _finish(tmp: Path, out: Path, directory: bool) -> None:
    with _critical():
        _finish_now(tmp, out, directory)


def _finish_now(tmp: Path, out: Path, directory: bool) -> None:
    claimed = _NO_REPLACE.get()
    replace = not (claimed is not None and out in claimed)
    if replace and os.path.lexists(out):
        problem = _replace_problem(out, directory)
        if problem:
            raise InputError(f"output {out} {problem}")
        if directory and os.path.isdir(out):
            _replace_folder(tmp, out)
        else:
            os.replace(tmp, out)
        return
    try:
        rename_noreplace(tmp, out)
    except FileExistsError:
        raise InputError(
            f"output {out} appeared while chaosynth was writing it; left as it is (pass --force to replace it)"
        ) from None


@contextlib.contextmanager
def atomic_path(output: str | os.PathLike, *, directory: bool = False) -> Iterator[Path]:
    """Yield a temporary path next to ``output``; rename it to ``output`` on success.

    The temporary name keeps the suffix of ``output`` so that writers choosing a
    format by extension still work.  On error the temporary file is removed and
    ``output`` is untouched.  A folder output gets the :data:`MARKER` file; an
    existing output is replaced only as the module rules allow
    (:class:`~chaosynth.errors.InputError` otherwise).
    """
    out = _absolute(output)
    parent = out.parent
    if directory:
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=parent))
    else:
        fd, name = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=f".tmp{out.suffix}", dir=parent)
        os.close(fd)
        tmp = Path(name)
    try:
        yield tmp
        if directory:
            _write_marker(tmp)
        # mkstemp/mkdtemp create owner-only files; give the output the usual
        # permissions (0666 / 0777 less the umask), like any newly written file.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, (0o777 if directory or tmp.is_dir() else 0o666) & ~umask)
        _finish(tmp, out, directory)
    except BaseException:
        if tmp.is_dir() and not tmp.is_symlink():
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        raise
