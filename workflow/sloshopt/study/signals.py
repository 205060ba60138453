"""Stop signals as exceptions, so every ``finally`` (the tools' cleanup) runs.

SIGINT already arrives as ``KeyboardInterrupt``; ``raising_stop_signals`` makes
SIGTERM (``kill``, ``timeout``, Slurm's ``scancel`` and time limit) and SIGHUP
(a closed terminal) arrive as ``Interrupted``.  Both derive from BaseException,
not Exception, so no ``except Exception`` turns a stop into a verdict.
"""

from __future__ import annotations

import signal
from contextlib import contextmanager

__all__ = ["Interrupted", "STOP_SIGNALS", "raising_stop_signals", "signal_name"]

STOP_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


class Interrupted(BaseException):
    """A stop signal was received; ``signum`` says which."""

    def __init__(self, signum: int):
        super().__init__(signal_name(signum))
        self.signum = signum


def signal_name(signum: int) -> str:
    """'SIGTERM' for 15, and so on."""
    return signal.Signals(signum).name


def _raise(signum, frame):
    raise Interrupted(signum)


@contextmanager
def raising_stop_signals():
    """Within the block, SIGTERM and SIGHUP raise ``Interrupted`` (main thread only)."""
    previous = {sig: signal.signal(sig, _raise) for sig in STOP_SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
