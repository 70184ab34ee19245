"""A BVH file as an ASF-style :class:`Skeleton` and AMC-style values, so the mocap pipeline runs on it.

:func:`bvh_skeleton` builds a :class:`BVHModel`: a :class:`Skeleton` whose
forward kinematics equal the BVH's (:func:`chaosynth.mocap.bvh.bvh_forward_kinematics`)
and a column map between the BVH MOTION block and ``Motion.values``.  Every
BVH joint ``J`` with parent ``P`` becomes two bones:

* ``J.offset``: from ``P`` to ``J``, length ``|OFFSET|`` along the OFFSET,
  no rotation; ``J``'s position channels (if any) are its ``tx ty tz`` dofs
  (:mod:`chaosynth.mocap.skeleton`: the end moves by ``R_P @ t``);
* ``J``: length 0, rotation dofs = ``J``'s rotation channels.  BVH channels
  ``Zrotation Xrotation Yrotation`` mean ``Rz @ Rx @ Ry``, which the ASF
  writes as the applied order ``dof ry rx rz``; the values are the file's
  own Euler angles, unchanged.

An ``End Site`` of ``J`` is a bone ``J.end``.  The BVH root's channels become
the root's (``Xposition`` -> ``TX`` ..., the rotation order as the root
``axis``), its OFFSET the root position.  No joint has limits.

So the channels the model sees are the file's numbers (Euler angles in the
file's own order, unwrapped over time by :class:`~chaosynth.mocap.motion.MotionEncoding`);
only the root's rotation is converted (to heading, pitch and roll, and back
to the file's order, choosing the Euler triple nearest the previous frame).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from chaosynth.errors import InputError
from chaosynth.mocap.formats.bvh import BVH
from chaosynth.mocap.skeleton import ROOT, Bone, Skeleton, Units, _frozen

if TYPE_CHECKING:
    from chaosynth.params import PredictParams

#: Candidate length units of a BVH file, metres per unit (the one putting the rest pose nearest
#: :data:`HUMAN_HEIGHT` is taken).
BVH_UNITS = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}

#: Height of a standing human, metres (only used to guess a BVH's length unit).
HUMAN_HEIGHT = 1.7

_POS = {"Xposition": "x", "Yposition": "y", "Zposition": "z"}
_ROT = {"Xrotation": "x", "Yrotation": "y", "Zrotation": "z"}


@dataclass(frozen=True, eq=False)
class BVHModel:
    """A BVH hierarchy as a :class:`Skeleton`.

    Attributes
    ----------
    bvh : BVH
    skeleton : Skeleton
    columns : np.ndarray [shape=(C,), dtype=int]
        BVH motion column of each ``Motion.values`` column.
    unit : str
        Length unit assumed (a key of :data:`BVH_UNITS`).
    """

    bvh: BVH
    skeleton: Skeleton
    columns: np.ndarray
    unit: str

    def values(self, motion: ArrayLike | None = None) -> np.ndarray:
        """``Motion.values [shape=(T, C)]`` of a BVH motion block (default the file's)."""
        m = self.bvh.motion if motion is None else np.asarray(motion, dtype=np.float64)
        return m[:, self.columns]

    def motion(self, values: ArrayLike) -> np.ndarray:
        """The BVH motion block ``[shape=(T, N)]`` of ``values [shape=(T, C)]``."""
        v = np.asarray(values, dtype=np.float64)
        out = np.zeros((len(v), self.bvh.motion.shape[1]))
        out[:, self.columns] = v
        return out


def _bone(name, ident, vec, dof=()) -> Bone:
    vec = np.asarray(vec, dtype=np.float64)
    length = float(np.linalg.norm(vec))
    direction = vec / length if length > 0 else np.array([0.0, 1.0, 0.0])
    return Bone(name=name, id=ident, direction=_frozen(direction), length=length, axis=_frozen(np.zeros(3)),
                axis_order="XYZ", dof=tuple(dof), limits=tuple((-np.inf, np.inf) for _ in dof))  # fmt: skip


def guess_unit(bvh: BVH) -> str:
    """The unit of :data:`BVH_UNITS` that makes the rest pose closest to :data:`HUMAN_HEIGHT` (log scale)."""
    from chaosynth.mocap.bvh_kinematics import bvh_forward_kinematics

    rest = BVH(bvh.names, bvh.parents, bvh.offsets, bvh.channels, bvh.end_sites, np.zeros((1, bvh.motion.shape[1])),
               bvh.frame_time)  # fmt: skip
    joints, ends = bvh_forward_kinematics(rest)
    pts = np.concatenate([joints[0], ends[0]])
    height = float(np.ptp(pts[:, 1]))
    if not height > 0:
        return "m"
    return min(BVH_UNITS, key=lambda u: abs(np.log(height * BVH_UNITS[u] / HUMAN_HEIGHT)))


def bvh_skeleton(bvh: BVH, *, unit: str | None = None) -> BVHModel:
    """Build the :class:`BVHModel` of a BVH file.

    Parameters
    ----------
    bvh : BVH
    unit : str, optional
        Length unit (a key of :data:`BVH_UNITS`); default :func:`guess_unit`.

    Raises
    ------
    InputError
        Several roots, a root without three position and three rotation
        channels, or a joint named ``root`` below the root.
    """
    name = bvh.text.name if bvh.text is not None else "<bvh>"
    if unit is None:
        unit = guess_unit(bvh)
    if unit not in BVH_UNITS:
        raise InputError(f"unit {unit!r}: expected one of {', '.join(BVH_UNITS)}")
    roots = [j for j, p in enumerate(bvh.parents) if p < 0]
    if roots != [0]:
        raise InputError(f"{name}: {len(roots)} ROOT hierarchies; one is supported")
    cols = bvh.channel_columns()
    root_ch = bvh.channels[0]
    if (
        len(root_ch) != 6
        or sorted(c for c in root_ch if c in _POS) != sorted(_POS)
        or sorted(c for c in root_ch if c in _ROT) != sorted(_ROT)
    ):
        raise InputError(f"{name}: the root joint {bvh.names[0]!r} has channels {' '.join(root_ch)}; "
                         "expected Xposition Yposition Zposition and three rotations")  # fmt: skip
    col_of: dict[str, int] = {}
    root_order = []
    for k, ch in enumerate(root_ch):
        key = ("T" if ch in _POS else "R") + ch[0]
        root_order.append(key)
        col_of[f"{ROOT}.{key}"] = cols[0].start + k
    root_axis = "".join(ch[0] for ch in root_ch if ch in _ROT)[::-1]
    bones: list[Bone] = []
    hierarchy: dict[str, str] = {}
    taken = {ROOT}

    def unique(label: str) -> str:
        out, k = label, 1
        while out in taken:
            k += 1
            out = f"{label}{k}"
        taken.add(out)
        return out

    node = {0: ROOT}
    for j in range(1, len(bvh.names)):
        jname = bvh.names[j]
        if jname in taken:
            raise InputError(f"{name}: joint name {jname!r} is used twice (or is the reserved 'root')")
        taken.add(jname)
        chs = bvh.channels[j]
        seg = unique(f"{jname}.offset")
        pos_dof = [(f"t{_POS[c]}", cols[j].start + k) for k, c in enumerate(chs) if c in _POS]
        rot_dof = [(f"r{_ROT[c]}", cols[j].start + k) for k, c in enumerate(chs) if c in _ROT][::-1]
        bones.append(_bone(seg, len(bones) + 1, bvh.offsets[j], [d for d, _ in pos_dof]))
        hierarchy[seg] = node[int(bvh.parents[j])]
        bones.append(_bone(jname, len(bones) + 1, np.zeros(3), [d for d, _ in rot_dof]))
        hierarchy[jname] = seg
        node[j] = jname
        for d, c in pos_dof:
            col_of[f"{seg}.{d}"] = c
        for d, c in rot_dof:
            col_of[f"{jname}.{d}"] = c
    for p, off in bvh.end_sites:
        end = unique(f"{bvh.names[p]}.end")
        bones.append(_bone(end, len(bones) + 1, off))
        hierarchy[end] = node[p]
    # hierarchy in depth-first order of the file (children of a joint in file order)
    order = {b.name: i for i, b in enumerate(bones)}
    hierarchy = dict(sorted(hierarchy.items(), key=lambda kv: order[kv[0]]))
    skel = Skeleton(
        name=bvh.names[0], units=Units(length=0.0254 / BVH_UNITS[unit]), root_order=tuple(root_order),
        root_axis=root_axis, root_position=_frozen(bvh.offsets[0]), root_orientation=_frozen(np.zeros(3)),
        bones=tuple(bones), hierarchy=hierarchy, source=name,
    )  # fmt: skip
    columns = np.array([col_of[c] for c in skel.channel_names()], dtype=np.int64)
    return BVHModel(bvh, skel, columns, unit)


def unwrap_from(values: np.ndarray, skeleton: Skeleton, start: int) -> np.ndarray:
    """Angles of frames ``start + 1 ..`` unwrapped so they continue frame ``start`` without 360° steps."""
    out = np.array(values, dtype=np.float64)
    ang = skeleton.angle_channels()
    out[start:, ang] = np.unwrap(out[start:, ang], period=360.0, axis=0)
    return out


def synthesize_bvh(
    model: BVHModel,
    n_total: int,
    *,
    params: PredictParams | None = None,
    start: int | None = None,
    limits: str = "observed",
    model_options: dict | None = None,
    on_stage: Callable[[str], None] | None = None,
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Continue the motion of a BVH file (:func:`~chaosynth.mocap.pipeline.synthesize_motion` on its channels).

    Parameters
    ----------
    model : BVHModel
    n_total : int
        Frames of the output, the input's frames ``0..start`` included.
    params : PredictParams, optional
        Default :data:`~chaosynth.mocap.pipeline.MOCAP_PARAMS`.
    start : int, optional
    limits : {"observed", "none"}
        A BVH has no joint limits, so both leave every value free.
    model_options : dict, optional
    on_stage : callable, optional

    Returns
    -------
    motion : np.ndarray [shape=(n_total, N)]
        BVH channels in file order; rows ``0..start`` are the file's values
        unchanged, angles of the continuation unwrapped from them.
    values : np.ndarray [shape=(n_total, C)]
        The same as ``Motion.values`` of ``model.skeleton``.
    stats : dict
    """
    from chaosynth.errors import ParameterError
    from chaosynth.mocap.pipeline import MOCAP_PARAMS, synthesize_motion

    if limits not in ("observed", "none"):
        raise ParameterError(f"limits: a BVH file has no joint limits; expected 'observed' or 'none', got {limits!r}")
    values = model.values()
    out, stats = synthesize_motion(values, n_total, skeleton=model.skeleton,
                                   params=MOCAP_PARAMS if params is None else params, start=start, limits="none",
                                   model_options=model_options, fps=model.bvh.fps, on_stage=on_stage)  # fmt: skip
    s = stats["start"]
    out = unwrap_from(out, model.skeleton, s)
    stats["limits"] = limits
    stats["bvh_unit"] = model.unit
    return model.motion(out), out, stats
