"""Acclaim motion files (AMC): :func:`read_amc`, :func:`write_amc` and :class:`Motion`.

An AMC file is a header (``#`` comments, ``:FULLY-SPECIFIED``, ``:DEGREES``) and
then frames: a frame number on its own line followed by one line per bone,
``name v1 v2 ...`` with one value per dof of the bone (``:root order`` for the
root).  Values are gathered into ``Motion.values`` in the column order of
:meth:`Skeleton.channel_names`; the order the bones had in the file is kept
for writing.  Angles are always held in degrees (a ``:RADIANS`` file is
converted on reading and back on writing).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.io.atomic import atomic_path
from chaosynth.io.text import is_number
from chaosynth.mocap.formats._text import fail, read_lines, split_lines
from chaosynth.mocap.skeleton import ROOT, Skeleton
from chaosynth.presets import MOCAP_FPS

DEFAULT_HEADER = (":FULLY-SPECIFIED", ":DEGREES")


@dataclass
class Motion:
    """A motion: one row of channel values per frame.

    Attributes
    ----------
    skeleton : Skeleton
    values : np.ndarray [shape=(T, C)]
        float64, columns in ``skeleton.channel_names()`` order; angles in degrees,
        root translation in file units.
    bone_order : tuple of str
        Order of the bone lines in each frame (``'root'`` included), used by the writer.
    header : tuple of str
        Header lines kept verbatim (without line endings).
    frame_numbers : np.ndarray [shape=(T,), dtype=int]
        None (the default) numbers the frames 1..T.
    fps : float
        Frames per second (AMC files do not store it; CMU uses 120).
    verbatim : tuple of tuple of str
        The bone lines of the first frames as they were read (set by the
        reader, carried by :meth:`with_values`).  :func:`write_amc` writes a
        frame's lines back verbatim while its values still equal
        ``verbatim_values`` (so a recording is reproduced to the file's own
        decimals); other frames are formatted.
    verbatim_values : np.ndarray [shape=(len(verbatim), C)], optional
        The values parsed from ``verbatim``.
    """

    skeleton: Skeleton
    values: np.ndarray
    bone_order: tuple[str, ...] = ()
    header: tuple[str, ...] = DEFAULT_HEADER
    frame_numbers: np.ndarray | None = None
    fps: float = MOCAP_FPS
    verbatim: tuple = ()
    verbatim_values: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self):
        vals = np.asarray(self.values, dtype=np.float64)
        c = self.skeleton.n_channels
        if vals.ndim != 2 or vals.shape[1] != c:
            raise ParameterError(
                f"values: expected shape (T, {c}) for skeleton {self.skeleton.source}, got {vals.shape}"
            )
        self.values = vals
        if not self.bone_order:
            self.bone_order = (ROOT,) + self.skeleton.amc_bone_order
        self.bone_order = tuple(self.bone_order)
        for b in self.bone_order:
            if b != ROOT and not self.skeleton.has_bone(b):
                raise ParameterError(f"bone_order: bone {b!r} is not in the skeleton {self.skeleton.source}")
        missing = set(self.skeleton.channel_slices()) - set(self.bone_order)
        if missing:
            raise ParameterError(f"bone_order: lacks bones with channels {sorted(missing)}")
        if self.frame_numbers is None:
            self.frame_numbers = np.arange(1, len(vals) + 1)
        self.frame_numbers = np.asarray(self.frame_numbers, dtype=np.int64)
        if self.frame_numbers.shape != (len(vals),):
            raise ParameterError(f"frame_numbers: expected shape ({len(vals)},), got {self.frame_numbers.shape}")
        self.header = tuple(self.header)
        if not (np.isfinite(self.fps) and self.fps > 0):
            raise ParameterError(f"fps: must be a positive number, got {self.fps!r}")
        self.verbatim = tuple(tuple(f) for f in self.verbatim)
        if self.verbatim:
            vv = None if self.verbatim_values is None else np.array(self.verbatim_values, dtype=np.float64)
            if vv is None or vv.shape != (len(self.verbatim), c):
                raise ParameterError("verbatim_values: expected one row of values per verbatim frame")
            self.verbatim_values = vv
        else:
            self.verbatim_values = None

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return len(self.values)

    @property
    def channel_names(self) -> list[str]:
        """Channel names of the skeleton, in ``values`` column order."""
        return self.skeleton.channel_names()

    def with_values(self, values: ArrayLike, *, keep: int = 0) -> Motion:
        """Same skeleton, header, bone order and fps; new values, frames numbered on from the first one's.

        The verbatim text of the first ``keep`` frames is carried, for the
        leading frames whose values are unchanged (:func:`write_amc` then
        writes them as they were read).
        """
        vals = np.asarray(values, dtype=np.float64)
        first = int(self.frame_numbers[0]) if len(self.values) else 1  # frame_numbers has one per row
        n = min(int(keep), len(self.verbatim), len(vals))
        same = 0
        while same < n and np.array_equal(vals[same], self.verbatim_values[same]):
            same += 1
        return Motion(self.skeleton, vals, self.bone_order, self.header, first + np.arange(len(vals)), self.fps,
                      self.verbatim[:same], self.verbatim_values[:same] if same else None)  # fmt: skip


def _radians(header) -> bool:
    return any(h.strip().upper().startswith(":RADIANS") for h in header)


def read_amc(path: str | os.PathLike, skeleton: Skeleton, *, fps: float = MOCAP_FPS) -> Motion:
    """Read an AMC file.

    Parameters
    ----------
    path : str or PathLike
    skeleton : Skeleton
        From :func:`~chaosynth.mocap.asf.read_asf`.
    fps : float
        Frame rate to record in the motion.

    Returns
    -------
    Motion

    Raises
    ------
    InputError
        A bone the skeleton lacks, a wrong number of values, a non-number, a
        frame with missing bones, no frames; the message names the file and line.

    Examples
    --------
    From the repository root, which holds ``samples/``:

    >>> from chaosynth.mocap.formats.amc import read_amc
    >>> from chaosynth.mocap.formats.asf import read_asf
    >>> walk = read_amc("samples/07_01.amc", read_asf("samples/07.asf"))
    >>> walk.n_frames, walk.values.shape, walk.fps
    (316, (316, 62), 120.0)
    """
    name, lines = read_lines(path)
    return _parse(lines, skeleton, name, fps)


def parse_amc(text: str, skeleton: Skeleton, *, name: str = "<string>", fps: float = MOCAP_FPS) -> Motion:
    """Parse AMC text; ``name`` is used in error messages."""
    return _parse(split_lines(text), skeleton, name, fps)


def _parse(lines: list[str], skel: Skeleton, name: str, fps: float) -> Motion:
    slices = skel.channel_slices()
    n_chan = skel.n_channels
    expected = {b: s.stop - s.start for b, s in slices.items()}
    # bones without dofs may appear with no values
    for b in skel.bone_names:
        expected.setdefault(b, 0)
    required = set(slices)
    header: list[str] = []
    rows: list[list[float]] = []
    frames: list[int] = []
    first_order: list[str] = []
    frame_line = 0
    seen: dict[str, int] = {}
    row: list[float] = []
    frame_text: list[str] = []
    texts: list[tuple[str, ...]] = []
    frame_lines: dict[int, int] = {}

    def close_frame():
        if len(seen) < len(required) or not required.issubset(seen):
            lacking = sorted(required - set(seen), key=list(slices).index)
            raise fail(name, frame_line, f"frame {frames[-1]} lacks bone(s) {', '.join(map(repr, lacking))}")
        rows.append(row)
        texts.append(tuple(frame_text))

    lineno = 0
    for lineno, raw in enumerate(lines, 1):
        line = raw.strip()
        if not line:
            continue
        if not frames:
            if line[0] in "#:":
                header.append(raw.rstrip("\r\n"))
                continue
            if not line.isdigit():
                raise fail(name, lineno, f"expected a frame number, found {line[:40]!r}")
        if line[0] == "#":
            continue
        if line.isdigit():
            number = int(line)
            if frames:
                close_frame()
                _check_frame_number(name, lineno, number, frames[-1], frame_lines)
            frames.append(number)
            frame_lines[number] = lineno
            frame_line = lineno
            seen = {}
            row = [0.0] * n_chan
            frame_text = []
            continue
        frame_text.append(raw)
        tok = line.split()
        bone = tok[0]
        n = expected.get(bone)
        if n is None:
            raise fail(name, lineno, f"bone {bone!r} is not in the skeleton {skel.source}")
        if len(tok) - 1 != n:
            what = " ".join(skel.root_order) if bone == ROOT else " ".join(skel.bone(bone).dof) or "none"
            raise fail(name, lineno, f"bone {bone!r} has {len(tok) - 1} values, expected {n} (dof {what})")
        if bone in seen:
            raise fail(name, lineno, f"bone {bone!r} appears twice in frame {frames[-1]} (first at line {seen[bone]})")
        seen[bone] = lineno
        if len(frames) == 1:
            first_order.append(bone)
        if n:
            try:
                vals = [float(t) for t in tok[1:]]
            except ValueError:
                bad = next(t for t in tok[1:] if not _is_float(t))
                raise fail(name, lineno, f"value {bad!r} of bone {bone!r} is not a number") from None
            total = sum(vals)
            if total - total != 0.0:
                raise fail(name, lineno, f"bone {bone!r} has a NaN or infinite value")
            s = slices[bone]
            row[s.start : s.stop] = vals
    if not frames:
        raise fail(name, max(lineno, 1), "no frames")
    close_frame()
    values = np.array(rows, dtype=np.float64)
    if _radians(header):
        values[:, skel.angle_channels()] = np.rad2deg(values[:, skel.angle_channels()])
    return Motion(skel, values, tuple(first_order), tuple(header), np.array(frames), fps, tuple(texts), values)


def _check_frame_number(name: str, lineno: int, number: int, previous: int, lines: dict[int, int]) -> None:
    """Frames must be numbered consecutively: refuse a repeat, a step back or a gap, naming the line."""
    if number == previous + 1:
        return
    if number in lines:
        raise fail(name, lineno, f"frame number {number} appears twice (first at line {lines[number]})")
    if number <= previous:
        raise fail(name, lineno, f"frame number {number} is out of order (it follows frame {previous})")
    missing = f"frame {previous + 1}" if number == previous + 2 else f"frames {previous + 1}-{number - 1}"
    raise fail(name, lineno, f"frame number {number} follows frame {previous}: {missing} missing "
                             f"(frames must be numbered consecutively)")  # fmt: skip


_is_float = is_number  # the readers' one number rule (chaosynth.io.text)


def format_number(x: float, decimals: int = 6) -> str:
    """``'%.{decimals}f'`` with trailing zeros removed; ``'-0'`` becomes ``'0'``."""
    s = f"{x:.{decimals}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def write_amc(path: str | os.PathLike, motion: Motion, *, decimals: int = 6) -> None:
    """Write ``motion`` as an AMC file (LF line endings), atomically.

    The header lines and the per-frame bone order of ``motion`` are reproduced;
    frames still holding the values they were read with are written back as
    read (``Motion.verbatim``); the others with ``decimals`` decimals,
    trailing zeros trimmed.

    Parameters
    ----------
    path : str or PathLike
    motion : Motion
    decimals : int
        Digits after the decimal point (the CMU files carry at most 6).

    Raises
    ------
    ParameterError
        Non-finite values or a bad ``decimals``.

    Examples
    --------
    Write the first 100 frames of a walk and read them back (from the repository
    root, which holds ``samples/``):

    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from chaosynth.mocap.formats.amc import read_amc, write_amc
    >>> from chaosynth.mocap.formats.asf import read_asf
    >>> skeleton = read_asf("samples/07.asf")
    >>> walk = read_amc("samples/07_01.amc", skeleton)
    >>> tmp = tempfile.TemporaryDirectory()
    >>> out = Path(tmp.name) / "walk.amc"
    >>> write_amc(out, walk.with_values(walk.values[:100], keep=100))
    >>> again = read_amc(out, skeleton)
    >>> again.n_frames, bool(np.array_equal(again.values, walk.values[:100]))
    (100, True)
    >>> tmp.cleanup()
    """
    if not isinstance(motion, Motion):
        raise ParameterError(f"motion: expected a Motion, got {type(motion).__name__}")
    if not isinstance(decimals, (int, np.integer)) or not 0 <= decimals <= 17:
        raise ParameterError(f"decimals: expected an integer in [0, 17], got {decimals!r}")
    values = motion.values
    if not np.all(np.isfinite(values)):
        raise ParameterError("motion.values: contains NaN or infinite values")
    skel = motion.skeleton
    if _radians(motion.header):
        values = values.copy()
        values[:, skel.angle_channels()] = np.deg2rad(values[:, skel.angle_channels()])
    slices = skel.channel_slices()
    out: list[str] = list(motion.header)
    n_verbatim = len(motion.verbatim)
    for t in range(len(values)):
        out.append(str(int(motion.frame_numbers[t])))
        if t < n_verbatim and np.array_equal(motion.values[t], motion.verbatim_values[t]):
            out.extend(motion.verbatim[t])
            continue
        row = values[t]
        for bone in motion.bone_order:
            s = slices.get(bone)
            if s is None:
                out.append(bone)
                continue
            out.append(" ".join([bone] + [format_number(x, decimals) for x in row[s].tolist()]))
    text = "\n".join(out) + "\n"
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
