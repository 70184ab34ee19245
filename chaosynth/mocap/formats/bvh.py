"""BVH files: export of ASF/AMC motions (:func:`write_bvh`), a reader (:func:`read_bvh`), writing back in a file's own layout.

The maths (the BVH channels of an ASF pose, :func:`~chaosynth.mocap.bvh_kinematics.bvh_motion`, and the
forward kinematics of a BVH, :func:`~chaosynth.mocap.bvh_kinematics.bvh_forward_kinematics`) is
:mod:`chaosynth.mocap.bvh_kinematics`; this module offers those names too.

Mapping from ASF to BVH (:func:`write_bvh`):

* ROOT ``root`` at the root translation, channels ``Xposition Yposition
  Zposition`` then three rotations;
* one JOINT per ASF bone, placed at the bone's *start* (its parent's end):
  OFFSET = parent bone's ``length · direction`` (zero under the root), in the
  chosen unit; its rotation is the bone's local rotation ``C · M · C⁻¹``;
* a bone without children gets an ``End Site`` at ``length · direction``;
* every joint has three rotation channels (zero for bones without dof) in
  ``rotation_order``, BVH semantics: channels ``Zrotation Xrotation
  Yrotation`` mean ``R = Rz @ Rx @ Ry`` (first channel outermost).

Angles in degrees; each channel is unwrapped over time so curves have no
360° jumps.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import ParameterError
from chaosynth.io.atomic import atomic_path
from chaosynth.io.text import is_number
from chaosynth.mocap.bvh_kinematics import (  # noqa: F401 (re-exported)
    UNITS,
    _check_order,
    _scale,
    bvh_forward_kinematics,
    bvh_motion,
)
from chaosynth.mocap.formats._text import fail, read_lines, to_float
from chaosynth.mocap.formats.amc import format_number
from chaosynth.mocap.skeleton import ROOT, Skeleton
from chaosynth.presets import MOCAP_FPS

_CHANNELS = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")


@dataclass
class BVH:
    """Contents of a BVH file.

    Attributes
    ----------
    names : list of str [length J]
        Joints in file order (depth first); the root first.
    parents : np.ndarray [shape=(J,), dtype=int]
        Parent index of each joint, -1 for a root.
    offsets : np.ndarray [shape=(J, 3)]
    channels : list of tuple of str [length J]
        e.g. ``('Xposition', 'Yposition', 'Zposition', 'Zrotation', 'Xrotation', 'Yrotation')``.
    end_sites : list of (int, np.ndarray [shape=(3,)])
        Parent joint index and offset of each ``End Site``.
    motion : np.ndarray [shape=(T, N)]
        All channels of all joints, in file order.
    frame_time : float
        Seconds per frame.
    text : BVHText, optional
        The file's own text (set by :func:`read_bvh`), for writing a motion
        back in the same layout (:func:`write_bvh_like`).
    """

    names: list
    parents: np.ndarray
    offsets: np.ndarray
    channels: list
    end_sites: list
    motion: np.ndarray
    frame_time: float
    text: BVHText | None = None

    @property
    def fps(self) -> float:
        """Frames per second: ``1 / frame_time``."""
        return 1.0 / self.frame_time

    def channel_columns(self) -> list[slice]:
        """Column slice of ``motion`` for each joint."""
        out, start = [], 0
        for ch in self.channels:
            out.append(slice(start, start + len(ch)))
            start += len(ch)
        return out


def write_bvh(
    path: str | os.PathLike,
    skeleton: Skeleton,
    values: ArrayLike,
    fps: float = MOCAP_FPS,
    *,
    rotation_order: str = "ZXY",
    units: str = "cm",
    decimals: int = 6,
) -> None:
    """Write a motion as BVH (LF line endings, atomically).

    Parameters
    ----------
    path : str or PathLike
    skeleton : Skeleton
    values : np.ndarray [shape=(T, C)]
        AMC channels in ``skeleton.channel_names()`` order.
    fps : float
    rotation_order : str
        Channel order of every joint's rotations, e.g. ``'ZXY'`` or ``'ZYX'``.
    units : {'m', 'cm', 'mm', 'in'}
        Length unit of OFFSETs and root positions.
    decimals : int
        Digits after the decimal point.

    Examples
    --------
    A walk's AMC values as BVH (from the repository root, which holds ``samples/``):

    >>> import tempfile
    >>> from pathlib import Path
    >>> from chaosynth.mocap.formats.amc import read_amc
    >>> from chaosynth.mocap.formats.asf import read_asf
    >>> from chaosynth.mocap.formats.bvh import read_bvh, write_bvh
    >>> skeleton = read_asf("samples/07.asf")
    >>> walk = read_amc("samples/07_01.amc", skeleton)
    >>> tmp = tempfile.TemporaryDirectory()
    >>> write_bvh(Path(tmp.name) / "walk.bvh", skeleton, walk.values, fps=walk.fps)
    >>> read_bvh(Path(tmp.name) / "walk.bvh").motion.shape[0]
    316
    >>> tmp.cleanup()
    """
    if not (np.isfinite(fps) and fps > 0):
        raise ParameterError(f"fps: must be a positive number, got {fps!r}")
    order = _check_order(rotation_order)
    motion = bvh_motion(skeleton, values, rotation_order=order, units=units)
    scale = _scale(units) * skeleton.units.metres_per_unit
    rot_ch = " ".join(f"{a}rotation" for a in order)
    num = lambda x: format_number(x, decimals)  # noqa: E731
    vec = lambda v: " ".join(num(x) for x in np.asarray(v, dtype=float) * scale)  # noqa: E731
    lines = ["HIERARCHY", f"ROOT {ROOT}", "{", "\tOFFSET 0 0 0",
             f"\tCHANNELS 6 Xposition Yposition Zposition {rot_ch}"]  # fmt: skip

    def emit(bone_name: str, offset, depth: int):
        tab = "\t" * depth
        bone = skeleton.bone(bone_name)
        lines.extend([f"{tab}JOINT {bone_name}", f"{tab}{{", f"{tab}\tOFFSET {vec(offset)}",
                      f"{tab}\tCHANNELS 3 {rot_ch}"])  # fmt: skip
        end = bone.length * np.asarray(bone.direction)
        kids = skeleton.children(bone_name)
        for c in kids:
            emit(c, end, depth + 1)
        if not kids:
            lines.extend([f"{tab}\tEnd Site", f"{tab}\t{{", f"{tab}\t\tOFFSET {vec(end)}", f"{tab}\t}}"])
        lines.append(f"{tab}}}")

    for c in skeleton.children(ROOT):
        emit(c, np.zeros(3), 1)
    lines.append("}")
    lines += ["MOTION", f"Frames: {len(motion)}", f"Frame Time: {1.0 / fps!r}"]
    lines += [" ".join(num(x) for x in row) for row in motion.tolist()]
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write("\n".join(lines) + "\n")


@dataclass
class BVHText:
    r"""Layout of a BVH file as read, so that a motion can be written back the same way.

    Attributes
    ----------
    name : str
        File name (for messages).
    head : list of str
        Every line up to and including ``Frame Time:``, verbatim.
    frames_line : int
        Index in ``head`` of the ``Frames:`` line.
    rows : list of str
        The motion lines, verbatim (blank lines left out).
    row_lines : list of int
        Their line numbers in the file.
    newline : str
        ``'\r\n'`` or ``'\n'``.
    number : NumberFormat
    """

    name: str
    head: list
    frames_line: int
    rows: list
    row_lines: list
    newline: str
    number: NumberFormat


@dataclass(frozen=True)
class NumberFormat:
    """How a BVH file writes its motion numbers.

    Attributes
    ----------
    decimals : int
        Digits after the point.
    fixed : bool
        Every number has exactly ``decimals`` digits (``'%.6f'``); else trailing zeros are trimmed.
    sep : str
        Between numbers (a space or a tab).
    prefix, suffix : str
        Leading and trailing whitespace of a motion line.
    """

    decimals: int = 6
    fixed: bool = False
    sep: str = " "
    prefix: str = ""
    suffix: str = ""

    def row(self, values: Iterable[float]) -> str:
        """One motion line for ``values`` in this format (without the newline)."""
        if self.fixed:
            parts = [f"{x:.{self.decimals}f}" for x in values]
        else:
            parts = [format_number(x, self.decimals) for x in values]
        return self.prefix + self.sep.join(parts) + self.suffix


def number_format(rows: list[str]) -> NumberFormat:
    """The :class:`NumberFormat` of motion lines (the first 200 are looked at)."""
    sample = rows[:200]
    if not sample:
        return NumberFormat()
    first = sample[0]
    body = first.strip()
    prefix = first[: len(first) - len(first.lstrip())]
    suffix = first[len(first.rstrip()) :]
    sep = "\t" if "\t" in body and " " not in body else " "
    decs = set()
    for row in sample:
        for tok in row.split():
            if "e" in tok or "E" in tok:
                decs.add(-1)
            else:
                decs.add(len(tok.split(".", 1)[1]) if "." in tok else 0)
    plain = {d for d in decs if d >= 0}
    decimals = max(plain) if plain else 6
    fixed = decs == {decimals}
    if -1 in decs:
        decimals = max(decimals, 6)
    return NumberFormat(decimals, fixed, sep, prefix, suffix)


def read_bvh(path: str | os.PathLike) -> BVH:
    """Read a BVH file (hierarchy and motion).

    Accepts any layout of whitespace (spaces, tabs), LF, CRLF or CR line
    endings, any channel order, position channels on any joint and ``End
    Site`` blocks.  The file's text is kept in ``BVH.text``.

    Returns
    -------
    BVH

    Raises
    ------
    InputError
        Malformed file (a motion line whose count of values differs from the
        channels of the hierarchy, no ``MOTION``, ``Frames: 0``, an unknown
        channel name, a non-number or non-finite value ...); the message
        names the file and line.

    Examples
    --------
    Read back a BVH written from a walk (from the repository root, which holds
    ``samples/``):

    >>> import tempfile
    >>> from pathlib import Path
    >>> from chaosynth.mocap.formats.amc import read_amc
    >>> from chaosynth.mocap.formats.asf import read_asf
    >>> from chaosynth.mocap.formats.bvh import read_bvh, write_bvh
    >>> skeleton = read_asf("samples/07.asf")
    >>> walk = read_amc("samples/07_01.amc", skeleton)
    >>> tmp = tempfile.TemporaryDirectory()
    >>> write_bvh(Path(tmp.name) / "walk.bvh", skeleton, walk.values[:50], fps=walk.fps)
    >>> bvh = read_bvh(Path(tmp.name) / "walk.bvh")
    >>> bvh.motion.shape[0], round(1 / bvh.frame_time)
    (50, 120)
    >>> tmp.cleanup()
    """
    name, lines = read_lines(path)
    with open(path, "rb") as fh:
        raw = fh.read(1 << 16)
    newline = "\r\n" if b"\r\n" in raw else "\n"
    motion_at = next((i for i, ln in enumerate(lines) if ln.strip().upper() == "MOTION"), len(lines) - 3)
    head_end = min(len(lines), motion_at + 3)
    tokens = [(t, i) for i, line in enumerate(lines[:head_end], 1)
              for t in line.replace("{", " { ").replace("}", " } ").split()]  # fmt: skip
    pos = 0

    def take(literal=None, what=None):
        """Next token; it must equal ``literal`` (case-insensitive) when given."""
        nonlocal pos
        if pos >= len(tokens):
            raise fail(name, len(lines), f"unexpected end of file (expected {what or repr(literal)})")
        tok, ln = tokens[pos]
        if literal is not None and tok.upper() != literal.upper():
            raise fail(name, ln, f"expected {literal!r}, found {tok!r}")
        pos += 1
        return tok, ln

    def numbers(n, what):
        out = []
        for _ in range(n):
            tok, ln = take(what=what)
            out.append(to_float(tok, name, ln, what))
        return out

    names: list[str] = []
    parents: list[int] = []
    offsets: list[list[float]] = []
    channels: list[tuple[str, ...]] = []
    ends: list[tuple[int, np.ndarray]] = []

    def joint(parent: int):
        jname, _ = take(what="joint name")
        idx = len(names)
        names.append(jname)
        parents.append(parent)
        take("{")
        take("OFFSET")
        offsets.append(numbers(3, "OFFSET"))
        tok, ln = take("CHANNELS")
        cnt_tok, ln = take(what="channel count")
        if not cnt_tok.isdigit():
            raise fail(name, ln, f"channel count {cnt_tok!r} is not an integer")
        chs = []
        for _ in range(int(cnt_tok)):
            ch, ln = take(what="channel name")
            if ch not in _CHANNELS:
                raise fail(name, ln, f"unknown channel {ch!r} of joint {jname!r} (expected one of "
                                     f"{', '.join(_CHANNELS)})")  # fmt: skip
            if ch in chs:
                raise fail(name, ln, f"channel {ch!r} appears twice in joint {jname!r}")
            chs.append(ch)
        channels.append(tuple(chs))
        while True:
            tok, ln = take(what="JOINT, End Site or }")
            key = tok.upper()
            if key == "}":
                return
            if key == "JOINT":
                joint(idx)
            elif key == "END":
                take("Site")
                take("{")
                take("OFFSET")
                ends.append((idx, np.array(numbers(3, "OFFSET"))))
                take("}")
            else:
                raise fail(name, ln, f"expected JOINT, End Site or '}}', found {tok!r}")

    take("HIERARCHY")
    while pos < len(tokens) and tokens[pos][0].upper() == "ROOT":
        take("ROOT")
        joint(-1)
    if not names:
        raise fail(name, tokens[pos][1] if pos < len(tokens) else len(lines), "no ROOT joint")
    if pos < len(tokens) and tokens[pos][0].upper() != "MOTION":
        tok, ln = tokens[pos]
        raise fail(name, ln, f"expected 'MOTION' after the hierarchy, found {tok!r}")
    if pos >= len(tokens):
        raise fail(name, len(lines), "no MOTION section after the hierarchy")
    _, ln = take("MOTION")
    tok, frames_ln = take("Frames:")
    tok, ln = take(what="frame count")
    if not tok.isdigit():
        raise fail(name, ln, f"frame count {tok!r} is not an integer")
    n_frames = int(tok)
    if n_frames == 0:
        raise fail(name, ln, "Frames: 0 -- the file has no motion")
    take("Frame")
    take("Time:")
    tok, ln = take(what="frame time")
    frame_time = to_float(tok, name, ln, "frame time")
    if not frame_time > 0:
        raise fail(name, ln, f"frame time must be positive, got {tok}")
    n_ch = sum(len(c) for c in channels)
    rows, texts, row_lines = [], [], []
    for i in range(ln, len(lines)):
        text = lines[i].strip()
        if not text:
            continue
        parts = text.split()
        if len(parts) != n_ch:
            raise fail(name, i + 1, f"motion line has {len(parts)} values, expected {n_ch} "
                                    f"(the channels of the hierarchy)")  # fmt: skip
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            bad = next(p for p in parts if not _isnum(p))
            raise fail(name, i + 1, f"value {bad!r} is not a number") from None
        total = sum(vals)
        if total - total != 0.0:
            raise fail(name, i + 1, "a NaN or infinite value")
        rows.append(vals)
        texts.append(lines[i])
        row_lines.append(i + 1)
    if len(rows) != n_frames:
        raise fail(name, len(lines), f"file declares {n_frames} frames but has {len(rows)}")
    head = lines[:ln]
    layout = BVHText(name, head, frames_ln - 1, texts, row_lines, newline, number_format(texts))
    return BVH(names, np.array(parents), np.array(offsets, dtype=float).reshape(-1, 3), channels, ends,
               np.array(rows, dtype=float).reshape(n_frames, n_ch), frame_time, layout)  # fmt: skip


def write_bvh_like(path: str | os.PathLike, bvh: BVH, motion: ArrayLike, *, keep: int | None = None) -> None:
    """Write ``motion`` in the layout of the file ``bvh`` was read from, atomically.

    The hierarchy and ``Frame Time`` lines are copied verbatim, ``Frames:``
    gets the new count, the leading rows of ``motion`` that still equal the
    file's (at most ``keep``, default all) are copied as written, and the
    others are formatted like the file's numbers (:class:`NumberFormat`),
    with its line ending.

    Parameters
    ----------
    path : str or PathLike
    bvh : BVH
        From :func:`read_bvh` (``bvh.text`` set).
    motion : np.ndarray [shape=(T, N)]
        Channel values in file order.
    keep : int, optional

    Examples
    --------
    Keep a BVH's hierarchy, write other motion (here its first 20 frames; from the
    repository root, which holds ``samples/``):

    >>> import tempfile
    >>> from pathlib import Path
    >>> from chaosynth.mocap.formats.amc import read_amc
    >>> from chaosynth.mocap.formats.asf import read_asf
    >>> from chaosynth.mocap.formats.bvh import read_bvh, write_bvh, write_bvh_like
    >>> skeleton = read_asf("samples/07.asf")
    >>> walk = read_amc("samples/07_01.amc", skeleton)
    >>> tmp = tempfile.TemporaryDirectory()
    >>> out = Path(tmp.name)
    >>> write_bvh(out / "walk.bvh", skeleton, walk.values[:50], fps=walk.fps)
    >>> bvh = read_bvh(out / "walk.bvh")
    >>> write_bvh_like(out / "short.bvh", bvh, bvh.motion[:20])
    >>> read_bvh(out / "short.bvh").motion.shape[0]
    20
    >>> tmp.cleanup()
    """
    if bvh.text is None:
        raise ParameterError("bvh: has no text layout (read it with read_bvh)")
    m = np.asarray(motion, dtype=np.float64)
    if m.ndim != 2 or m.shape[1] != bvh.motion.shape[1] or len(m) < 1:
        raise ParameterError(f"motion: expected shape (T, {bvh.motion.shape[1]}), got {m.shape}")
    if not np.all(np.isfinite(m)):
        raise ParameterError("motion: contains NaN or infinite values")
    tx = bvh.text
    head = list(tx.head)
    fl = head[tx.frames_line]
    head[tx.frames_line] = re.sub(r"(Frames:\s*)\d+", lambda g: f"{g.group(1)}{len(m)}", fl, count=1, flags=re.I)
    n_keep = min(len(m), len(tx.rows), len(m) if keep is None else int(keep))
    out = head
    for t in range(len(m)):
        if t < n_keep and np.array_equal(m[t], bvh.motion[t]):
            out.append(tx.rows[t])
        else:
            n_keep = min(n_keep, t)
            out.append(tx.number.row(m[t].tolist()))
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(tx.newline.join(out) + tx.newline)


_isnum = is_number  # the readers' one number rule (chaosynth.io.text)
