"""Stopping a run cleanly on a signal: SIGTERM (a batch system's time limit) and SIGINT (Ctrl-C).

The first SIGTERM or SIGINT only sets a flag.  The time loop looks at it after every step
(under MPI the flag is reduced over the ranks, so a signal sent to one rank stops all of them
at the same step), writes a checkpoint and the time series, and raises :class:`Interrupted`;
``lesph run`` then exits with the shell's status for that signal, 128 + signal number (143 for
SIGTERM, 130 for SIGINT).  ``lesph run --restart`` continues bitwise-identically to a run that
was never stopped, since a checkpoint may be taken at any step.

A second signal while the step is being finished stops at once (:class:`Interrupted` raised
from the handler; under MPI, ``MPI_Abort`` of every rank, since the signal may have reached one
rank only); every file is written atomically, so the previous snapshot and checkpoint stay
whole.
"""

from __future__ import annotations

import signal
import sys

NAMES = {signal.SIGTERM: "SIGTERM", signal.SIGINT: "SIGINT"}


def exit_status(signum: int) -> int:
    """The shell's exit status of a process ended by signal ``signum``: 128 + signum."""
    return 128 + int(signum)


class Interrupted(Exception):
    """The run was stopped by a signal; ``signum`` is the signal, ``checkpoint`` the checkpoint
    written on the way out (None if none could be)."""

    def __init__(self, signum: int, message: str, checkpoint=None):
        super().__init__(message)
        self.signum = int(signum)
        self.checkpoint = checkpoint

    @property
    def status(self) -> int:
        return exit_status(self.signum)


class StopRequests:
    """Signal handlers for SIGTERM and SIGINT that record the first signal in ``signum``.

    Use as a context manager around a run: the previous handlers come back on exit."""

    def __init__(self, announce: bool = True):
        self.signum = 0
        self.announce = announce
        self._previous: dict = {}

    def _handler(self, signum, frame):
        if self.signum:
            from . import parallel
            if parallel.launched_by_mpiexec():
                # this rank alone may have the signal: the others would wait for it in their
                # next collective, so end them all (the last checkpoint stays)
                print(f"lesph: error: stopped at once by a second {NAMES[signum]} (MPI rank "
                      f"{parallel.rank()}); the last checkpoint is kept", file=sys.stderr,
                      flush=True)
                parallel.abort(exit_status(signum))
            raise Interrupted(signum, f"stopped at once by a second {NAMES[signum]}")
        self.signum = signum
        if self.announce:
            print(f"lesph: {NAMES[signum]} received: finishing the step and writing a checkpoint "
                  f"(send it again to stop at once)", file=sys.stderr, flush=True)

    def __enter__(self):
        for s in NAMES:
            self._previous[s] = signal.signal(s, self._handler)
        return self

    def __exit__(self, *exc):
        for s, h in self._previous.items():
            signal.signal(s, h)
        self._previous.clear()
        return False
