"""SIGTERM and SIGHUP take the path of Ctrl-C: clean-up, one line, exit 128 + signal.

``timeout``, systemd and ``docker stop`` send SIGTERM; a closed terminal sends
SIGHUP.  Their default action kills the process at once, leaving the hidden
temporary output behind and the pool workers running.  Inside
:func:`signals_as_interrupts` each of SIGINT, SIGTERM and SIGHUP ends the pool
workers and raises :class:`Terminated` (a ``KeyboardInterrupt``) in the main
thread, so every ``finally`` and the atomic writers clean up as for Ctrl-C.
A second signal during the clean-up is ignored, and one arriving while an
output is renamed into place waits until the rename is done (the output ends
complete or absent, never half-replaced).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from typing import Iterator

SIGNALS = tuple(s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)) if s is not None)


class Terminated(KeyboardInterrupt):
    """Raised in the main thread when the process receives ``signum``."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = int(signum)

    @property
    def exit_code(self) -> int:
        """The shell's exit code for the signal: ``128 + signum``."""
        return 128 + self.signum

    @property
    def message(self) -> str:
        """``'interrupted'`` for SIGINT, else ``'terminated by SIG...'``."""
        if self.signum == signal.SIGINT:
            return "interrupted"
        return f"terminated by {signal.Signals(self.signum).name}"


@contextlib.contextmanager
def signals_as_interrupts() -> Iterator[None]:
    """Within the block, SIGINT/SIGTERM/SIGHUP raise :class:`Terminated` (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    fired: list[int] = []

    def handler(signum, _frame):
        from chaosynth.io import atomic

        if fired:
            return  # already cleaning up
        if atomic.in_final_rename():
            atomic.hold_signal(signum)  # raised again when the output is in place
            return
        fired.append(signum)
        from chaosynth.parallel import terminate_workers

        terminate_workers()
        raise Terminated(signum)

    old = {}
    try:
        for sig in SIGNALS:
            old[sig] = signal.signal(sig, handler)
        yield
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)
