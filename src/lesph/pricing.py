"""What a run costs before it starts: particles, time steps, wall time and disk
(``lesph run --dry-run``, ``lesph study --dry-run``), and the refusal of a run whose outputs
would not fit on its disk   [docs/usage.md, "Pricing a run"].

* **Particles and the time step** are the run's own: the case's particles are made (a packed
  start is packed, or read from the packing cache, as the run would), and dt is the run's
  first-step limit (:meth:`lesph.simulation.Simulation.choose_dt`).  The number of steps is
  that of dt_0 from t_0 to t_end, landing on each snapshot time, capped by ``time.max_steps``;
  dt stays within a few per cent of dt_0 where the acoustic limit rules (c_0 = U / Ma >>
  max|u|).
* **Wall time** comes from a short calibration: :data:`CALIBRATION_STEPS` steps of the run
  itself, with its thread count, after one untimed step (the first pays for loading the
  compiled kernels); the median step time times the number of steps.  Snapshots and
  checkpoints are not in it (a few seconds each at 10^6 particles).
* **Disk**: the snapshots (:func:`lesph.io.vtk.vtp_size` of the run's own fields, from the
  state and the scheme's declared outputs, in the snapshot precision, times their number from
  the schedule), the checkpoints (their arrays; ``output.checkpoint_keep`` of them, and one
  more while the next is written) and the time series.
"""

from __future__ import annotations

import math
import shutil
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .io.vtk import vtp_size
from .particles import Particles
from .schedule import TIME_TOL

CALIBRATION_STEPS = 3
SERIES_BYTES_PER_VALUE = 24            # a CSV number with its comma


@dataclass
class Outputs:
    """The disk a run's outputs take (bytes)."""

    snapshots: int
    snapshot_bytes: int
    checkpoints: int                   # files on disk at most at once
    checkpoint_bytes: int
    series_bytes: int

    @property
    def total(self) -> int:
        return (self.snapshots * self.snapshot_bytes + self.checkpoints * self.checkpoint_bytes
                + self.series_bytes)


@dataclass
class Price:
    particles: int
    dt0: float
    dt_limit: str
    steps: int
    step_s: float | None               # calibrated wall seconds per step (None: not measured)
    threads: int
    outputs: Outputs

    @property
    def wall_s(self) -> float | None:
        return None if self.step_s is None else self.step_s * self.steps


def events(t0: float, t_end: float, every: float) -> int:
    """Multiples of ``every`` in (t0, t_end] (0 for every <= 0), with the schedules'
    tolerance."""
    if every <= 0 or t_end <= t0:
        return 0
    return max(0, math.floor(t_end / every + TIME_TOL) - math.floor(t0 / every + TIME_TOL))


def snapshot_count(t0: float, t_end: float, every: float) -> int:
    """The snapshots a run from t0 to t_end writes: the first, one at each multiple of
    ``every``, and the last unless it fell on one."""
    n = events(t0, t_end, every)
    on_grid = every > 0 and n > 0 and abs(t_end / every - round(t_end / every)) <= TIME_TOL
    return 1 + n + (0 if on_grid else 1)


def particle_count(sim) -> int:
    """Particles of the whole run (every rank's owned ones under MPI)."""
    owned = sim.halo.owned(sim.state.n)
    return int(sum(sim.comm.allgather(owned))) if sim.decomposed else int(owned)


def snapshot_layout(sim) -> dict[str, tuple[int, str]]:
    """(components, dtype) of each field of the run's snapshots: the state's (their arrays)
    and the scheme's (their declared kinds, float64), without evaluating anything."""
    st = sim.state
    out = {name: (int(np.prod(getattr(st, f).shape[:-1], dtype=np.int64)),
                  getattr(st, f).dtype.str) for name, f in Particles.SNAPSHOT.items()}
    out |= {name: (c, "<f8") for name, c in sim.scheme.snapshot_components().items()}
    return {k: v for k, v in out.items() if k in sim.snapshot_names}


def outputs(sim, steps: int | None = None) -> Outputs:
    """The disk of an initialised run's outputs from its time to t_end; ``steps`` (when known)
    sizes the time series."""
    op, tp = sim.op, sim.tp
    n = particle_count(sim)
    snap = vtp_size(n, snapshot_layout(sim), sim.setup.dim, op["snapshot_precision"])
    t_end = tp["t_end"]
    count = snapshot_count(sim.t, t_end, op["snapshot_every"])
    if tp["max_steps"] > 0:
        count = min(count, tp["max_steps"] - sim.step_count + 1)
    per = sum(np.dtype(getattr(sim.state, f).dtype).itemsize
              * int(np.prod(getattr(sim.state, f).shape[:-1], dtype=np.int64))
              for f in Particles.stored(sim.setup.walls))
    per += sim.setup.dim * 8                                  # the neighbour-build positions
    ckpt = n * per + sim.work.nbytes + 64 * 1024              # + attributes, HDF5 metadata
    rows = 0 if steps is None else steps // max(1, op["series_every"]) + 1
    series = rows * len(sim.series_columns()) * SERIES_BYTES_PER_VALUE
    return Outputs(count, snap, op["checkpoint_keep"] + 1, ckpt, series)


def _ceil(span: float, dt: float) -> int:
    return max(0, math.ceil(span / dt * (1 - TIME_TOL))) if span > 0 else 0


def steps_to_end(sim, dt: float) -> int:
    """Steps from the run's time to t_end at a constant dt, each snapshot time landed on
    exactly (the step before it is shortened, as the time loop does), capped by
    time.max_steps."""
    tp = sim.tp
    t0, t_end, every = sim.t, tp["t_end"], sim.op["snapshot_every"]
    k = events(t0, t_end, every)
    if k == 0:
        steps = _ceil(t_end - t0, dt)
    else:
        first = (math.floor(t0 / every + TIME_TOL) + 1) * every
        last = (math.floor(t_end / every + TIME_TOL)) * every
        steps = (_ceil(first - t0, dt) + (k - 1) * _ceil(every, dt)
                 + _ceil(t_end - last, dt))
    steps = max(1, steps)
    if tp["max_steps"] > 0:
        steps = min(steps, max(0, tp["max_steps"] - sim.step_count))
    return steps


def price(params: dict, calibrate: bool = True, log=None) -> Price:
    """The price of a new run of ``params`` (nothing is written; a packed start is packed or
    read from its cache, as the run itself would); ``calibrate``: time
    :data:`CALIBRATION_STEPS` steps of it (otherwise no wall time)."""
    from .simulation import Simulation
    sim = Simulation(params)
    sim.initialise()
    k1 = sim._rhs(sim.state.x, sim.state.u, sim.state.rho)
    dt0, limit = sim.choose_dt(k1)
    steps = steps_to_end(sim, dt0)
    out = outputs(sim, steps)
    step_s = None
    if calibrate and steps > 0:
        if log is not None:
            log(f"lesph: calibrating: {CALIBRATION_STEPS + 1} steps of the run itself")
        # the time loop's guards (t_end, the snapshot landing) must not shorten these steps
        sim.tp = {**sim.tp, "t_end": sim.t + 1e3 * dt0}
        sim.snapshots.next = math.inf
        sim.step()
        times = []
        for _ in range(CALIBRATION_STEPS):
            t0 = time.perf_counter()
            sim.step()
            times.append(time.perf_counter() - t0)
        step_s = statistics.median(times)
    return Price(particle_count(sim), dt0, limit, steps, step_s, sim.threads, out)


def check_disk(sim, run_dir) -> Outputs:
    """Refuse (:class:`lesph.rundir.RunDirError`, one line) a run whose outputs would not fit
    in the free space of ``run_dir``'s file system; returns their estimate."""
    from .rundir import RunDirError
    need = outputs(sim)

    def check():
        where, free = free_bytes(run_dir)
        if need.total > free:
            raise RunDirError(
                f"the run's outputs would take about {size(need.total)} ({need.snapshots} "
                f"snapshots of {size(need.snapshot_bytes)}, {need.checkpoints} checkpoints of "
                f"{size(need.checkpoint_bytes)}) but {where} has {size(free)} free; write "
                f"fewer snapshots (output.snapshot_every) or make room")
    sim.out.collective(check)
    return need


def free_bytes(path) -> tuple[Path, int]:
    """(the nearest existing directory at or above ``path``, its free bytes)."""
    p = Path(path).absolute()
    while not p.exists():
        p = p.parent
    return p, shutil.disk_usage(p).free


def size(b: float) -> str:
    for unit, k in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= k:
            return f"{b / k:.3g} {unit}"
    return f"{int(b)} B"


def duration(s: float) -> str:
    if s >= 3600:
        return f"{s / 3600:.1f} h"
    if s >= 60:
        return f"{s / 60:.1f} min"
    return f"{s:.0f} s"


def describe(p: Price) -> str:
    """One line: particles, dt, steps, wall time, disk."""
    o = p.outputs
    wall = ("wall time not calibrated" if p.wall_s is None else
            f"~{duration(p.wall_s)} on {p.threads} thread{'s' if p.threads > 1 else ''} "
            f"({p.step_s:.3g} s/step, calibrated on {CALIBRATION_STEPS} steps of this run)")
    return (f"{p.particles} particles, dt = {p.dt0:.3g} ({p.dt_limit}), {p.steps} steps, "
            f"{wall}; disk {size(o.total)}: {o.snapshots} snapshots of "
            f"{size(o.snapshot_bytes)}, up to {o.checkpoints} checkpoints of "
            f"{size(o.checkpoint_bytes)}, series {size(o.series_bytes)}")
