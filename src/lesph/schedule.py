"""Output schedules: when snapshots, checkpoints and time-series rows are due.

Two kinds, both derived from the run's time and step alone (nothing to checkpoint, so a
restarted run sees the same schedule as one that was never stopped):

* :class:`TimeSchedule` -- every ``every`` of simulated time, on the multiples of ``every``
  (the time step lands on them exactly; 0 = never);
* :class:`StepSchedule` -- every ``every`` steps (0 = never).
"""

from __future__ import annotations

import math

# relative tolerance of "t is a multiple of every" and of "t has reached t_end" (round-off of
# accumulated time steps)
TIME_TOL = 1e-9


def next_time(t: float, every: float) -> float:
    """First multiple of ``every`` after t (inf when every <= 0); tolerant of round-off."""
    if every <= 0:
        return math.inf
    return (math.floor(t / every + TIME_TOL) + 1.0) * every


class TimeSchedule:
    """Events at the multiples of ``every`` of simulated time."""

    def __init__(self, every: float, t: float = 0.0):
        self.every = float(every)
        self.next = next_time(t, self.every)

    def due(self, t: float, eps: float) -> bool:
        """True when t has reached the next event (within eps)."""
        return t >= self.next - eps

    def advance(self, t: float) -> None:
        """Move the next event past t."""
        self.next = next_time(t, self.every)


class StepSchedule:
    """Events every ``every`` steps."""

    def __init__(self, every: int):
        self.every = int(every)

    def due(self, step: int) -> bool:
        return self.every > 0 and step % self.every == 0
