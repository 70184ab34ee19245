"""Acclaim skeleton files (ASF): :func:`read_asf`, :func:`parse_asf` and :class:`Skeleton`.

Conventions (CMU / Acclaim):

* lengths are in file units; metres = value / ``units.length`` × 0.0254;
* every angle stored in a :class:`Skeleton` is in degrees (a file with
  ``angle rad`` is converted; ``units.angle`` records what the file said);
* ``axis 0 0 20 XYZ``: the three numbers are the angles about the axes in the
  order written, applied in that order (``C = Rz @ Ry @ Rx`` for ``XYZ``);
* the root has no bone: its channels are named by ``:root order``.

The parser accepts LF and CRLF line endings, blank lines, ``#`` comments, bones
without ``dof``, ``limits`` spread over several lines and a ``:documentation``
section.  Malformed files raise :class:`~chaosynth.errors.InputError` naming the
file and the line.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field

import numpy as np

from chaosynth.errors import ParameterError
from chaosynth.mocap._text import fail, read_lines, split_lines, to_float

ROOT = "root"
ROTATION_DOFS = ("rx", "ry", "rz")
BONE_DOFS = ("rx", "ry", "rz", "tx", "ty", "tz", "l")
ROOT_CHANNELS = ("TX", "TY", "TZ", "RX", "RY", "RZ")
INCH = 0.0254

#: Order of the bones on each frame of the CMU (Vicon) AMC files.
CMU_AMC_ORDER = (
    "lowerback", "upperback", "thorax", "lowerneck", "upperneck", "head",
    "rclavicle", "rhumerus", "rradius", "rwrist", "rhand", "rfingers", "rthumb",
    "lclavicle", "lhumerus", "lradius", "lwrist", "lhand", "lfingers", "lthumb",
    "rfemur", "rtibia", "rfoot", "rtoes", "lfemur", "ltibia", "lfoot", "ltoes",
)  # fmt: skip

_PAIR = re.compile(r"\(\s*([^\s()]+)\s+([^\s()]+)\s*\)")


def _frozen(values) -> np.ndarray:
    arr = np.array(values, dtype=np.float64)
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class Units:
    """``:units`` of an ASF file.

    Attributes
    ----------
    mass : float
    length : float
        Length multiplier: metres = value / length × 0.0254 (CMU: 0.45).
    angle : str
        ``'deg'`` or ``'rad'`` as written in the file.
    """

    mass: float = 1.0
    length: float = 1.0
    angle: str = "deg"

    @property
    def metres_per_unit(self) -> float:
        """Scale from file lengths (and AMC root translations) to metres."""
        return INCH / self.length


@dataclass(frozen=True, eq=False)
class Bone:
    """One ``begin ... end`` block of ``:bonedata``.

    Attributes
    ----------
    name : str
    id : int
    direction : np.ndarray [shape=(3,)]
        Bone direction in world coordinates at the rest pose.
    length : float
        In file units.
    axis : np.ndarray [shape=(3,)]
        Angles (degrees) of the local frame C, one per letter of ``axis_order``.
    axis_order : str
        e.g. ``'XYZ'``.
    dof : tuple of str
        Degrees of freedom in AMC order, e.g. ``('rx', 'ry', 'rz')``; may be empty.
    limits : tuple of (float, float)
        One ``(lo, hi)`` per dof; ``(-inf, inf)`` when the file gives none.
    """

    name: str
    id: int
    direction: np.ndarray
    length: float
    axis: np.ndarray
    axis_order: str = "XYZ"
    dof: tuple[str, ...] = ()
    limits: tuple[tuple[float, float], ...] = ()

    def __eq__(self, other):
        if not isinstance(other, Bone):
            return NotImplemented
        return (
            (self.name, self.id, self.length, self.axis_order, self.dof, self.limits)
            == (other.name, other.id, other.length, other.axis_order, other.dof, other.limits)
            and np.array_equal(self.direction, other.direction)
            and np.array_equal(self.axis, other.axis)
        )

    __hash__ = None


@dataclass(frozen=True, eq=False)
class Skeleton:
    """A parsed ASF skeleton.

    Attributes
    ----------
    name : str
        ``:name`` of the file.
    units : Units
    root_order : tuple of str
        AMC order of the root channels, e.g. ``('TX', 'TY', 'TZ', 'RX', 'RY', 'RZ')``.
    root_axis : str
        Order in which the root rotations are applied, e.g. ``'XYZ'``.
    root_position : np.ndarray [shape=(3,)]
        Added to the root translation (file units).
    root_orientation : np.ndarray [shape=(3,)]
        Degrees, one per letter of ``root_axis``: the root's local frame.
    bones : tuple of Bone
        In file order.
    hierarchy : dict of str to str
        Parent name of each bone (``'root'`` for the top bones), children listed
        in hierarchy order.
    version : str
    documentation : str
    source : str
        File name the skeleton came from (used in error messages).
    """

    name: str
    units: Units
    root_order: tuple[str, ...]
    root_axis: str
    root_position: np.ndarray
    root_orientation: np.ndarray
    bones: tuple[Bone, ...]
    hierarchy: dict[str, str]
    version: str = ""
    documentation: str = ""
    source: str = "<string>"
    _index: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_index", {b.name: i for i, b in enumerate(self.bones)})

    def __eq__(self, other):
        if not isinstance(other, Skeleton):
            return NotImplemented
        return (
            (self.name, self.units, self.root_order, self.root_axis, self.bones)
            == (other.name, other.units, other.root_order, other.root_axis, other.bones)
            and list(self.hierarchy.items()) == list(other.hierarchy.items())
            and np.array_equal(self.root_position, other.root_position)
            and np.array_equal(self.root_orientation, other.root_orientation)
            and (self.version, self.documentation) == (other.version, other.documentation)
        )

    __hash__ = None

    # -- bones -------------------------------------------------------------------
    @property
    def bone_names(self) -> tuple[str, ...]:
        """Bone names in file order (without ``'root'``)."""
        return tuple(b.name for b in self.bones)

    def bone(self, name: str) -> Bone:
        """The bone called ``name`` (:class:`ParameterError` if absent)."""
        try:
            return self.bones[self._index[name]]
        except KeyError:
            raise ParameterError(f"bone {name!r} is not in the skeleton {self.source}") from None

    def has_bone(self, name: str) -> bool:
        return name in self._index

    def children(self, name: str) -> tuple[str, ...]:
        """Children of ``name`` (a bone or ``'root'``) in hierarchy order."""
        return tuple(c for c, p in self.hierarchy.items() if p == name)

    def topological_order(self) -> tuple[str, ...]:
        """Bone names, each after its parent: depth first from the root, children in hierarchy order."""
        out: list[str] = []
        stack = list(reversed(self.children(ROOT)))
        while stack:
            b = stack.pop()
            out.append(b)
            stack.extend(reversed(self.children(b)))
        return tuple(out)

    # -- channels ----------------------------------------------------------------
    @property
    def amc_bone_order(self) -> tuple[str, ...]:
        """Bones carrying channels, in the canonical column order of ``Motion.values``.

        The CMU/Vicon per-frame order when the skeleton has exactly the CMU bones
        with dofs (so a flattened CMU frame is a row of values), else file order.
        """
        with_dof = [b.name for b in self.bones if b.dof]
        if sorted(with_dof) == sorted(CMU_AMC_ORDER):
            return CMU_AMC_ORDER
        return tuple(with_dof)

    def channel_names(self) -> list[str]:
        """Channel names of a fully-specified AMC frame.

        Returns
        -------
        list of str [length C]
            ``['root.TX', ..., 'root.RZ', 'lowerback.rx', ...]`` (62 for CMU).
        """
        names = [f"{ROOT}.{c}" for c in self.root_order]
        for b in self.amc_bone_order:
            names.extend(f"{b}.{d}" for d in self.bone(b).dof)
        return names

    def channel_limits(self) -> np.ndarray:
        """``(lo, hi)`` per channel, parallel to :meth:`channel_names`.

        Returns
        -------
        np.ndarray [shape=(C, 2)]
            ``(-inf, inf)`` for the root and for dofs without limits.
        """
        rows = [(-np.inf, np.inf)] * len(self.root_order)
        for b in self.amc_bone_order:
            rows.extend(self.bone(b).limits)
        return np.array(rows, dtype=np.float64).reshape(-1, 2)

    def angle_channels(self) -> np.ndarray:
        """Which channels are angles (degrees), parallel to :meth:`channel_names`.

        Returns
        -------
        np.ndarray [shape=(C,), dtype=bool]
        """
        flags = [c.startswith("R") for c in self.root_order]
        for b in self.amc_bone_order:
            flags.extend(d in ROTATION_DOFS for d in self.bone(b).dof)
        return np.array(flags, dtype=bool)

    @property
    def n_channels(self) -> int:
        return len(self.root_order) + sum(len(self.bone(b).dof) for b in self.amc_bone_order)

    def channel_slices(self) -> dict[str, slice]:
        """Column slice of ``'root'`` and of each bone with dofs in ``Motion.values``."""
        out = {ROOT: slice(0, len(self.root_order))}
        start = len(self.root_order)
        for b in self.amc_bone_order:
            n = len(self.bone(b).dof)
            out[b] = slice(start, start + n)
            start += n
        return out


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
        self.root = {"order": ROOT_CHANNELS, "axis": "XYZ", "position": (0.0, 0.0, 0.0),
                     "orientation": (0.0, 0.0, 0.0)}  # fmt: skip
        self.root_seen = False
        self.doc: list[str] = []
        self.bones: list[dict] = []
        self.bone = None  # block being read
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
            self.root["order"] = order
        elif key == "axis":
            ax = tok[1].upper() if len(tok) > 1 else ""
            if sorted(ax) != ["X", "Y", "Z"]:
                raise self.err(lineno, f"root axis {ax!r} must be a permutation of XYZ")
            self.root["axis"] = ax
        elif key in ("position", "orientation"):
            self.root[key] = self.floats(tok[1:], 3, lineno, f"root {key}")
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
            self.add_limits(line, lineno)
            return
        self.limits_open = False
        if key == "end":
            self.finish_bone(lineno)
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
            self.add_limits(line.split(None, 1)[1] if len(tok) > 1 else "", lineno)
        elif key in ("bodymass", "cofmass"):
            pass
        else:
            raise self.err(lineno, f"unknown bone keyword {tok[0]!r}")

    def add_limits(self, text, lineno):
        rest = _PAIR.sub("", text).strip()
        if rest:
            raise self.err(lineno, f"limits must be '(lo hi)' pairs, found {rest!r}")
        for lo, hi in _PAIR.findall(text):
            lo_v = to_float(lo, self.name, lineno, "limit", allow_inf=True)
            hi_v = to_float(hi, self.name, lineno, "limit", allow_inf=True)
            if lo_v > hi_v:
                raise self.err(lineno, f"limit ({lo} {hi}) has lower bound above upper bound")
            self.bone["limits"].append((lo_v, hi_v))

    def finish_bone(self, lineno):
        b = self.bone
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
        root_order=tuple(p.root["order"]),
        root_axis=p.root["axis"],
        root_position=_frozen(p.root["position"]),
        root_orientation=_frozen(np.array(p.root["orientation"]) * to_deg),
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
