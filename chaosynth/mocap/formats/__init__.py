"""Motion-capture file formats, apart from the maths: readers and writers only.

* :mod:`chaosynth.mocap.formats.asf` — :func:`read_asf`, :func:`parse_asf` (a :class:`~chaosynth.mocap.skeleton.Skeleton`)
* :mod:`chaosynth.mocap.formats.amc` — :func:`read_amc`, :func:`parse_amc`, :func:`write_amc`, :class:`Motion`
* :mod:`chaosynth.mocap.formats.bvh` — :func:`read_bvh`, :func:`write_bvh`, :func:`write_bvh_like`
  (and the BVH's own forward kinematics, :func:`bvh_forward_kinematics`)

The modules ``chaosynth.mocap.asf``, ``amc`` and ``bvh`` re-export these names, so older imports keep working.
"""
