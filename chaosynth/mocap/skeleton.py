"""The skeleton data model: :class:`Skeleton`, :class:`Bone`, :class:`Units` (read from ASF files).

Conventions (CMU / Acclaim):

* lengths are in file units; metres = value / ``units.length`` × 0.0254;
* every angle stored in a :class:`Skeleton` is in degrees (a file with
  ``angle rad`` is converted by the reader; ``units.angle`` records what the file said);
* ``axis 0 0 20 XYZ``: the three numbers are the angles about the axes in the
  order written, applied in that order (``C = Rz @ Ry @ Rx`` for ``XYZ``);
* the root has no bone: its channels are named by ``:root order``.

The ASF reader is :mod:`chaosynth.mocap.formats.asf` (:func:`read_asf`); the
forward kinematics of a skeleton driven by AMC values are
:mod:`chaosynth.mocap.kinematics`, whose functions (:func:`forward_kinematics`,
:func:`joint_names`, ...) this module also offers, as it did before they moved.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from chaosynth.errors import ParameterError

__all__ = [
    "ROOT", "ROTATION_DOFS", "BONE_DOFS", "ROOT_CHANNELS", "INCH", "CMU_AMC_ORDER", "Units", "Bone", "Skeleton",
]  # fmt: skip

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

    # Defining __eq__ (and not __hash__) leaves the class unhashable, as its array fields are.
    def __eq__(self, other):
        if not isinstance(other, Bone):
            return NotImplemented
        return (
            (self.name, self.id, self.length, self.axis_order, self.dof, self.limits)
            == (other.name, other.id, other.length, other.axis_order, other.dof, other.limits)
            and np.array_equal(self.direction, other.direction)
            and np.array_equal(self.axis, other.axis)
        )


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

    # Defining __eq__ (and not __hash__) leaves the class unhashable, as its array fields are.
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
        """Whether ``name`` is a bone of this skeleton."""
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
        """Number of columns of ``Motion.values``: root channels plus every bone's dofs."""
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


#: The forward kinematics, once in this module (:mod:`chaosynth.mocap.kinematics`); imported on first use.
_KINEMATICS = ("joint_names", "parent_indices", "root_transform", "local_rotations", "forward_kinematics",
               "global_rotations", "bone_lengths")  # fmt: skip


def __getattr__(name: str):
    if name in _KINEMATICS:
        from chaosynth.mocap import kinematics

        return getattr(kinematics, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
