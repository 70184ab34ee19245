"""chaosynth: make short recordings of repetitive motion last as long as you like.

The numerical core (``chaosynth.embedding``, ``chaosynth.neighbours``,
``chaosynth.predict``) works on numpy arrays only; file formats live in
``chaosynth.io`` and ``chaosynth.mocap``; the command line in ``chaosynth.cli``.
"""

__version__ = "0.1.0"
