"""Acclaim skeleton files (ASF): :func:`read_asf` and :func:`parse_asf` make a :class:`Skeleton`.

The data model and its conventions are :mod:`chaosynth.mocap.skeleton`.

The parser accepts LF and CRLF line endings, blank lines, ``#`` comments, bones
without ``dof``, ``limits`` spread over several lines and a ``:documentation``
section.  Malformed files raise :class:`~chaosynth.errors.InputError` naming the
file and the line.
"""

from __future__ import annotations

import os
import re
from typing import Any

import numpy as np

from chaosynth.mocap.formats._text import fail, read_lines, split_lines, to_float
from chaosynth.mocap.skeleton import BONE_DOFS, ROOT, ROOT_CHANNELS, ROTATION_DOFS, Bone, Skeleton, Units, _frozen

__all__ = ["read_asf", "parse_asf"]

_PAIR = re.compile(r"\(\s*([^\s()]+)\s+([^\s()]+)\s*\)")


# ----------------------------------------------------------------------------------
def read_asf(path: str | os.PathLike) -> Skeleton:
    """Read an ASF file.

    Parameters
    ----------
    path : str or PathLike

    Returns
    -------
    Skeleton

    Raises
    ------
    InputError
        Unreadable or malformed file; the message names the file and line.

    Examples
    --------
    From the repository root, which holds ``samples/``:

    >>> from chaosynth.mocap.formats.asf import read_asf
    >>> skeleton = read_asf("samples/07.asf")
    >>> skeleton.root_order, len(skeleton.bones)
    (('TX', 'TY', 'TZ', 'RX', 'RY', 'RZ'), 30)
    """
    name, lines = read_lines(path)
    return _parse(lines, name)


def parse_asf(text: str, name: str = "<string>") -> Skeleton:
    """Parse ASF text; ``name`` is used in error messages and as ``Skeleton.source``."""
    return _parse(split_lines(text), name)


class _Parser:
    def __init__(self, name: str):
        self.name = name
        self.meta = {"name": "", "version": ""}
        self.units = Units()
        self.root_order: tuple[str, ...] = ROOT_CHANNELS
        self.root_axis = "XYZ"
        self.root_position: tuple[float, ...] = (0.0, 0.0, 0.0)
        self.root_orientation: tuple[float, ...] = (0.0, 0.0, 0.0)
        self.root_seen = False
        self.doc: list[str] = []
        self.bones: list[dict] = []
        self.bone: dict[str, Any] | None = None  # block being read
        self.limits_open = False
        self.hier: dict[str, str] = {}
        self.hier_lines: dict[str, int] = {}
        self.in_hier_block = False

    def err(self, lineno, msg):
        return fail(self.name, lineno, msg)

    def floats(self, tokens, n, lineno, what):
        if len(tokens) != n:
            raise self.err(lineno, f"{what} needs {n} numbers, got {len(tokens)}")
        return tuple(to_float(t, self.name, lineno, what) for t in tokens)

    # -- sections --------------------------------------------------------------
    def units_line(self, tok, lineno):
        key = tok[0].lower()
        if len(tok) < 2:
            raise self.err(lineno, f"units {key!r} has no value")
        if key == "angle":
            unit = tok[1].lower()
            if unit not in ("deg", "rad"):
                raise self.err(lineno, f"angle unit {tok[1]!r} is not 'deg' or 'rad'")
            self.units = Units(self.units.mass, self.units.length, unit)
        elif key in ("mass", "length"):
            v = to_float(tok[1], self.name, lineno, f"units {key}")
            if key == "length" and not v > 0:
                raise self.err(lineno, f"units length must be positive, got {tok[1]}")
            self.units = Units(**{**self.units.__dict__, key: v})

    def root_line(self, tok, lineno):
        key = tok[0].lower()
        self.root_seen = True
        if key == "order":
            order = tuple(t.upper() for t in tok[1:])
            bad = [t for t in order if t not in ROOT_CHANNELS]
            if bad or len(set(order)) != len(order):
                raise self.err(lineno, f"root order {' '.join(tok[1:])!r} must use distinct TX TY TZ RX RY RZ")
            self.root_order = order
        elif key == "axis":
            ax = tok[1].upper() if len(tok) > 1 else ""
            if sorted(ax) != ["X", "Y", "Z"]:
                raise self.err(lineno, f"root axis {ax!r} must be a permutation of XYZ")
            self.root_axis = ax
        elif key in ("position", "orientation"):
            values = self.floats(tok[1:], 3, lineno, f"root {key}")
            if key == "position":
                self.root_position = values
            else:
                self.root_orientation = values
        else:
            raise self.err(lineno, f"unknown root keyword {tok[0]!r}")

    def bone_line(self, tok, line, lineno):
        key = tok[0].lower()
        if self.bone is None:
            if key != "begin":
                raise self.err(lineno, f"expected 'begin' of a bone, found {tok[0]!r}")
            self.bone = {"line": lineno, "limits": [], "limits_line": None}
            return
        b = self.bone
        if self.limits_open and line.lstrip().startswith("("):
            self.add_limits(b, line, lineno)
            return
        self.limits_open = False
        if key == "end":
            self.finish_bone(b, lineno)
        elif key == "begin":
            raise self.err(lineno, f"'begin' inside the bone that starts at line {b['line']} (missing 'end')")
        elif key == "id":
            try:
                b["id"] = int(tok[1])
            except (IndexError, ValueError):
                raise self.err(lineno, f"bone id must be an integer, got {' '.join(tok[1:])!r}") from None
        elif key == "name":
            if len(tok) != 2:
                raise self.err(lineno, "bone name must be one word")
            b["name"] = tok[1]
        elif key == "direction":
            b["direction"] = self.floats(tok[1:], 3, lineno, "direction")
        elif key == "length":
            (b["length"],) = self.floats(tok[1:], 1, lineno, "length")
            if b["length"] < 0:
                raise self.err(lineno, f"bone length {tok[1]} is negative")
        elif key == "axis":
            order = "XYZ"
            nums = tok[1:]
            if len(nums) == 4:
                order = nums[3].upper()
                nums = nums[:3]
                if sorted(order) != ["X", "Y", "Z"]:
                    raise self.err(lineno, f"axis order {order!r} must be a permutation of XYZ")
            b["axis"] = self.floats(nums, 3, lineno, "axis")
            b["axis_order"] = order
        elif key == "dof":
            dof = tuple(t.lower() for t in tok[1:])
            bad = [d for d in dof if d not in BONE_DOFS]
            if bad or len(set(dof)) != len(dof):
                raise self.err(lineno, f"dof {' '.join(tok[1:])!r}: each must be one of {' '.join(BONE_DOFS)}, once")
            b["dof"] = dof
        elif key == "limits":
            b["limits_line"] = lineno
            self.limits_open = True
            self.add_limits(b, line.split(None, 1)[1] if len(tok) > 1 else "", lineno)
        elif key in ("bodymass", "cofmass"):
            pass
        else:
            raise self.err(lineno, f"unknown bone keyword {tok[0]!r}")

    def add_limits(self, b, text, lineno):
        rest = _PAIR.sub("", text).strip()
        if rest:
            raise self.err(lineno, f"limits must be '(lo hi)' pairs, found {rest!r}")
        for lo, hi in _PAIR.findall(text):
            lo_v = to_float(lo, self.name, lineno, "limit", allow_inf=True)
            hi_v = to_float(hi, self.name, lineno, "limit", allow_inf=True)
            if lo_v > hi_v:
                raise self.err(lineno, f"limit ({lo} {hi}) has lower bound above upper bound")
            b["limits"].append((lo_v, hi_v))

    def finish_bone(self, b, lineno):
        start = b["line"]
        for key in ("name", "direction", "length"):
            if key not in b:
                raise self.err(start, f"bone block (lines {start}-{lineno}) has no {key!r}")
        dof = b.get("dof", ())
        limits = b["limits"]
        if limits and len(limits) != len(dof):
            raise self.err(b["limits_line"], f"bone {b['name']!r} has {len(dof)} dof but {len(limits)} limits")
        if not limits:
            limits = [(-np.inf, np.inf)] * len(dof)
        if any(o["name"] == b["name"] for o in self.bones):
            raise self.err(start, f"bone {b['name']!r} is defined twice")
        b["dof"], b["limits"], b["end"] = dof, limits, lineno
        self.bones.append(b)
        self.bone = None

    def hierarchy_line(self, tok, lineno):
        key = tok[0].lower()
        if key == "begin":
            self.in_hier_block = True
            return
        if key == "end":
            self.in_hier_block = False
            return
        parent = tok[0]
        known = {b["name"] for b in self.bones}
        if parent != ROOT and parent not in known:
            raise self.err(lineno, f"hierarchy parent {parent!r} is not a bone of :bonedata")
        for child in tok[1:]:
            if child not in known:
                raise self.err(lineno, f"hierarchy child {child!r} is not a bone of :bonedata")
            if child in self.hier:
                raise self.err(lineno, f"bone {child!r} already has parent {self.hier[child]!r} "
                               f"(line {self.hier_lines[child]})")  # fmt: skip
            self.hier[child] = parent
            self.hier_lines[child] = lineno


def _parse(lines: list[str], name: str) -> Skeleton:
    p = _Parser(name)
    section = None
    last = len(lines)
    for lineno, raw in enumerate(lines, 1):
        if section == "documentation" and not raw.lstrip().startswith(":"):
            p.doc.append(raw.strip())
            continue
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        tok = line.split()
        if tok[0].startswith(":"):
            if p.bone is not None:
                start = p.bone["line"]
                raise p.err(lineno, f"section {tok[0]} inside the bone that starts at line {start} (missing 'end')")
            section = tok[0][1:].lower()
            if section in ("name", "version"):
                p.meta[section] = " ".join(tok[1:])
            continue
        if section == "units":
            p.units_line(tok, lineno)
        elif section == "root":
            p.root_line(tok, lineno)
        elif section == "bonedata":
            p.bone_line(tok, line, lineno)
        elif section == "hierarchy":
            p.hierarchy_line(tok, lineno)
        elif section is None:
            raise p.err(lineno, f"expected a ':keyword' section, found {tok[0]!r}")
        # other sections (e.g. :skin) are ignored
    if p.bone is not None:
        raise p.err(last, f"bone that starts at line {p.bone['line']} has no 'end'")
    if not p.bones:
        raise p.err(last, "no bones (missing :bonedata section)")
    if not p.root_seen:
        raise p.err(last, "no :root section")
    for b in p.bones:
        if b["name"] not in p.hier:
            raise p.err(b["line"], f"bone {b['name']!r} is not in the :hierarchy")
    _check_reachable(p, last)
    to_deg = (180.0 / np.pi) if p.units.angle == "rad" else 1.0
    bones = tuple(
        Bone(
            name=b["name"],
            id=int(b.get("id", i + 1)),
            direction=_frozen(b["direction"]),
            length=float(b["length"]),
            axis=_frozen(np.array(b.get("axis", (0.0, 0.0, 0.0))) * to_deg),
            axis_order=b.get("axis_order", "XYZ"),
            dof=b["dof"],
            limits=tuple(
                (lo * to_deg, hi * to_deg) if d in ROTATION_DOFS else (lo, hi)
                for d, (lo, hi) in zip(b["dof"], b["limits"])
            ),
        )
        for i, b in enumerate(p.bones)
    )
    hierarchy = dict(p.hier)  # insertion order = hierarchy listing order
    return Skeleton(
        name=p.meta["name"],
        units=p.units,
        root_order=tuple(p.root_order),
        root_axis=p.root_axis,
        root_position=_frozen(p.root_position),
        root_orientation=_frozen(np.array(p.root_orientation) * to_deg),
        bones=bones,
        hierarchy=hierarchy,
        version=p.meta["version"],
        documentation="\n".join(p.doc).strip(),
        source=name,
    )


def _check_reachable(p: _Parser, last: int) -> None:
    seen = {ROOT}
    frontier = [ROOT]
    children: dict[str, list[str]] = {}
    for c, par in p.hier.items():
        children.setdefault(par, []).append(c)
    while frontier:
        n = frontier.pop()
        for c in children.get(n, ()):
            if c not in seen:
                seen.add(c)
                frontier.append(c)
    for c in p.hier:
        if c not in seen:
            raise p.err(p.hier_lines[c], f"bone {c!r} is not connected to the root (cycle in :hierarchy)")
