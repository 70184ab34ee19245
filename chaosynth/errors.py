"""Project exceptions.

Every error a user can cause is a :class:`ChaosynthError`; the CLI turns it into a
one-line ``Error: ...`` and exit code 1.
"""


class ChaosynthError(Exception):
    """Base class of every error chaosynth raises on purpose."""


class ParameterError(ChaosynthError, ValueError):
    """A function argument has the wrong shape, type or value."""


class InputError(ChaosynthError):
    """An input file is missing, unreadable or malformed."""
