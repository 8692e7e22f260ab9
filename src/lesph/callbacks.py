"""Callbacks: a function of the simulation run after the steps its schedule names, the way to
sample a run (or act on it) without writing one's own time loop.

    from lesph.callbacks import Callback
    rows = []
    sample = Callback(lambda sim: rows.append((sim.t, sim.state.u.max())), every_t=0.05)
    sim.run(callbacks=[sample])          # or lesph.app.start(params, out, callbacks=[sample])

A schedule is any of ``every_t`` (simulated seconds: the time step lands on its multiples, as
on the snapshot times), ``every_steps`` and ``every_wall`` (wall-clock seconds; under MPI the
ranks agree, any rank whose interval is up decides); ``at_end`` calls it once more after the
last step unless it ran at that step.  It runs after lesph's own outputs of the step (series,
snapshot, checkpoint) and before a signal ends the run.  A callback must not change the
state if the run is to stay bitwise what it would be without it; ``sim.state`` is on the
backend's device (``sim.backend.to_host`` brings an array back).  Its schedules start at the
time :meth:`lesph.simulation.Simulation.run` starts (a restart's included).
"""

from __future__ import annotations

import math
import time
from typing import Callable

from .config import ConfigError
from .schedule import TimeSchedule


class Callback:
    """``f(sim)`` every ``every_t`` s of simulated time, every ``every_steps`` steps and/or every
    ``every_wall`` s of wall time, and at the end with ``at_end``."""

    def __init__(self, f: Callable, every_t: float = 0.0, every_steps: int = 0,
                 every_wall: float = 0.0, at_end: bool = False):
        if not callable(f):
            raise ConfigError(f"Callback: f must be a function of the simulation, got {f!r}")
        for name, v in (("every_t", every_t), ("every_steps", every_steps),
                        ("every_wall", every_wall)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"Callback: {name} must be a finite number >= 0, got {v!r}")
        if every_steps != int(every_steps):
            raise ConfigError(f"Callback: every_steps must be a whole number, got {every_steps}")
        if not (every_t or every_steps or every_wall or at_end):
            raise ConfigError("Callback: give every_t, every_steps, every_wall or at_end")
        self.f, self.every_t, self.every_steps = f, float(every_t), int(every_steps)
        self.every_wall, self.at_end = float(every_wall), bool(at_end)
        self.times = TimeSchedule(self.every_t)
        self._wall0 = time.perf_counter()
        self.last_step = None

    def start(self, t: float) -> None:
        """The schedules from time t and now."""
        self.times = TimeSchedule(self.every_t, t)
        self._wall0 = time.perf_counter()

    @property
    def next_t(self) -> float:
        """The next simulated time it is due at (inf without ``every_t``): a step lands there."""
        return self.times.next

    def due(self, sim, eps: float) -> bool:
        """Whether it runs after the step ``sim`` just made."""
        # collective when it has a wall schedule: every rank asks at every step
        wall = self.every_wall > 0 and sim.comm.any(
            time.perf_counter() - self._wall0 >= self.every_wall)
        return (wall or self.times.due(sim.t, eps)
                or (self.every_steps > 0 and sim.step_count % self.every_steps == 0))

    def __call__(self, sim) -> None:
        self.f(sim)
        self.times.advance(sim.t)
        if self.every_wall > 0:
            self._wall0 = time.perf_counter()
        self.last_step = sim.step_count
