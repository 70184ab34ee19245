"""Motion capture: CMU ASF/AMC and BVH I/O, forward kinematics, rendering, encodings.

Modules (import them directly; nothing is imported here):

* :mod:`chaosynth.mocap.asf` — :func:`read_asf`, :class:`Skeleton`
* :mod:`chaosynth.mocap.amc` — :func:`read_amc`, :func:`write_amc`, :class:`Motion`
* :mod:`chaosynth.mocap.skeleton` — :func:`forward_kinematics`, :func:`joint_names`
* :mod:`chaosynth.mocap.bvh` — :func:`write_bvh`, :func:`read_bvh`, :func:`write_bvh_like`
* :mod:`chaosynth.mocap.bvhmotion` — :func:`bvh_skeleton` (a BVH as a Skeleton), :func:`synthesize_bvh`
* :mod:`chaosynth.mocap.render` — :func:`render_stick_figure`
* :mod:`chaosynth.mocap.motion` — :class:`MotionEncoding`, :func:`clamp_to_limits`, gait metrics
"""
