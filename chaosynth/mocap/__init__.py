"""Motion capture: CMU ASF/AMC I/O, forward kinematics, BVH export, rendering, encodings.

Modules (import them directly; nothing is imported here):

* :mod:`chaosynth.mocap.asf` — :func:`read_asf`, :class:`Skeleton`
* :mod:`chaosynth.mocap.amc` — :func:`read_amc`, :func:`write_amc`, :class:`Motion`
* :mod:`chaosynth.mocap.skeleton` — :func:`forward_kinematics`, :func:`joint_names`
* :mod:`chaosynth.mocap.bvh` — :func:`write_bvh`, :func:`read_bvh`
* :mod:`chaosynth.mocap.render` — :func:`render_stick_figure`
* :mod:`chaosynth.mocap.motion` — :class:`MotionEncoding`, :func:`clamp_to_limits`, gait metrics
"""
