"""Input paths: say precisely why a path cannot be read as an input file."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from chaosynth.errors import InputError


def input_file(path: str | os.PathLike, *, folder_ok: bool = False) -> Path:
    """``path`` as a Path when it is a regular file (or, with ``folder_ok``, a folder).

    Raises
    ------
    InputError
        "no such file" when nothing is there (or a link leads nowhere), "is a
        folder" for a folder, and "not a regular file" for a device such as
        ``/dev/zero``, a FIFO or a socket (reading those would never end or
        block).
    """
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise InputError(f"{p}: no such file") from None
    except NotADirectoryError:
        raise InputError(f"{p}: no such file (a part of the path is not a folder)") from None
    except OSError as exc:
        raise InputError(f"{p}: cannot read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(st.st_mode):
        if folder_ok:
            return p
        raise InputError(f"{p}: is a folder, not a file")
    if not stat.S_ISREG(st.st_mode):
        what = (
            "a FIFO (named pipe)"
            if stat.S_ISFIFO(st.st_mode)
            else "a socket"
            if stat.S_ISSOCK(st.st_mode)
            else "a device"
            if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode)
            else "special"
        )
        raise InputError(f"{p}: not a regular file ({what}); give a file")
    return p
