"""Motion capture: CMU ASF/AMC and BVH I/O, forward kinematics, rendering, encodings, synthesis.

Modules (import them directly; nothing is imported here):

* :mod:`chaosynth.mocap.formats` — the file formats, apart from the maths:
  :mod:`~chaosynth.mocap.formats.asf` (:func:`read_asf`), :mod:`~chaosynth.mocap.formats.amc`
  (:func:`read_amc`, :func:`write_amc`, :class:`Motion`), :mod:`~chaosynth.mocap.formats.bvh`
  (:func:`read_bvh`, :func:`write_bvh`, :func:`write_bvh_like`); the old paths
  ``chaosynth.mocap.asf``, ``amc``, ``bvh`` re-export them
* :mod:`chaosynth.mocap.skeleton` — the data model: :class:`Skeleton`, :class:`Bone`, :class:`Units`
* :mod:`chaosynth.mocap.kinematics` — :func:`forward_kinematics`, :func:`joint_names`
  (also importable from :mod:`~chaosynth.mocap.skeleton`)
* :mod:`chaosynth.mocap.bvh_kinematics` — BVH channels of a pose, forward kinematics of a BVH
* :mod:`chaosynth.mocap.rotations` — Euler angles and rotation matrices
* :mod:`chaosynth.mocap.bvhmotion` — :func:`bvh_skeleton` (a BVH as a Skeleton), :func:`synthesize_bvh`
* :mod:`chaosynth.mocap.motion` — :class:`MotionEncoding`, :func:`clamp_to_limits`
* :mod:`chaosynth.mocap.pipeline` — :func:`synthesize_motion`, re-exporting the pieces:
  :mod:`~chaosynth.mocap.model` (fit, iterate and decode the model), :mod:`~chaosynth.mocap.limits`
  (joint limits), :mod:`~chaosynth.mocap.contacts` (:func:`keep_contacts`),
  :mod:`~chaosynth.mocap.positions` (:func:`synthesize_positions`)
* :mod:`chaosynth.mocap.cleanup` — loop seams, spread, foot planting
* :mod:`chaosynth.mocap.gait`, :mod:`chaosynth.mocap.quality` — gait metrics, the quality report
* :mod:`chaosynth.mocap.render` — :func:`render_stick_figure`
"""
