"""The time loop: the time-step rule, neighbour maintenance, blow-up detection and the time series;
outputs are written on their schedules by the run directory (:mod:`lesph.rundir`).

A :class:`Simulation` is built from resolved parameters.  It makes the backend named by
``numerics.backend`` and hands it to the scheme, the neighbour table, the integrator and the
diagnostics; the particle state lives on that backend's device for the whole run.
"""

from __future__ import annotations

from functools import cached_property
import os
import time

import numpy as np

from . import budget
from .backends import make as make_backend
from .cases import get as get_case
from .config import ConfigError
from .diagnostics import Diagnostics
from .domain import wrap
from .forces import wall_forces
from . import motion
from . import probes as probe_specs
from .integrators import RK4
from .kernels import kernel_radius
from .neighbours import NeighbourList
from .halo import Halo
from .parallel import comm
from .particles import WALL, Particles
from .progress import Progress
from .schedule import TIME_TOL, StepSchedule, TimeSchedule
from .schemes import SCHEMES
from .stop import NAMES as SIGNAL_NAMES
from .stop import Interrupted


class BlowUp(RuntimeError):
    """The run became unphysical (NaN/Inf, density out of band, particle lost)."""


SERIES_BASE = ["t", "step", "dt", "dt_limit", "E_K", "E_C", "E_P"]

# a time step below this fraction of t_end means the run has stalled
DT_COLLAPSE = 1e-12

# The table is rebuilt at a step's start (with the particles reordered by cell) when it would
# not last the step: when the particles, moved on by LOOKAHEAD max|u| dt (the last step's dt),
# would pass skin/2.  A table that expires at a later stage is rebuilt there, in the storage
# order of the step, and a run whose tables always expired mid-step would never reorder: its
# neighbours drift apart in memory as the flow mixes (decaying turbulence at L/dx = 600: +68 %
# per step by tU/L = 2.6).  The margin covers the shifting velocity and the acceleration over a
# step; a step it does not cover still rebuilds mid-step.
LOOKAHEAD = 1.25


class Simulation:
    """One run: built from resolved parameters (see :func:`lesph.runconfig.resolve`).

    ``run_dir``: where outputs go (None: nothing is written).
    """

    def __init__(self, params: dict, run_dir: str | os.PathLike | None = None):
        from .rundir import RunDir
        self.params = params
        self.case = get_case(params["case"])
        self.case_params = params[params["case"]]
        self.setup = self.case.setup(self.case_params)
        num = params["numerics"]
        self.backend = make_backend(num["backend"], num["threads"])
        self.comm = comm()
        try:
            self.nlist = NeighbourList(self.setup.box, kernel_radius(self.setup.h),
                                       num["neighbour_skin"] * self.setup.dx, self.backend)
        except ValueError as e:              # a box too small for the kernel (a case file's)
            raise ConfigError(f"case {params['case']}: {e}") from None
        # under mpiexec (any rank count, 1 included) this rank's block of the box; otherwise
        # the single process's empty halo
        self.decomposed = self.comm.parallel
        if self.decomposed:
            from .parallel.decomposition import Decomposition
            self.halo = Decomposition(self.comm, self.backend, self.setup.box, self.nlist)
        else:
            self.halo = Halo(self.backend)
        self.nlist.halo = self.halo
        self.scheme = SCHEMES[params["scheme"]](params[params["scheme"]], self.setup,
                                                self.backend, self.halo)
        self.scheme.budget = bool(num["energy_budget"])
        # moving wall bodies: number -> Motion (lesph.motion); the wall passes compile their
        # motion terms only for a case that has some
        make = getattr(self.case, "motion", None)
        self.motions = motion.check(make(self.case_params, self.setup), self.setup.dim) \
            if make is not None else {}
        self.nbody = max(self.motions, default=0)
        self.scheme.motion = bool(self.motions)
        self.scheme.rotation = motion.rotates(self.motions)
        # the time at which the case's particles show the moving bodies (R(t0) = I): the
        # run's first time (a checkpoint keeps it)
        self.motion_t0 = 0.0
        self._dt_step = 0.0           # the step's dt, for the stage times of its right-hand sides
        # int_0^t P_X dt per budget term, the Shepard-filter energy loss, and E_K + E_C at t=0
        self.work = np.zeros(len(self.scheme.budget_terms))
        self.q_filter = 0.0
        self.E0 = None
        self.integrator = RK4(self.backend)
        self.diagnostics = Diagnostics(self.backend, self.setup.dim, self.halo)
        self.tp = params["time"]
        self.op = params["output"]
        self.snapshot_names               # output.snapshot_fields checked before any output
        self.cfl = {"acoustic": self.tp["cfl_acoustic"], "viscous": self.tp["cfl_viscous"],
                    "force": self.tp["cfl_force"]}
        self.out = RunDir(run_dir, self.comm) if run_dir is not None else None
        self.state: Particles | None = None
        self.t = 0.0
        self.step_count = 0
        self.dt = 0.0
        self.dt_limit = ""
        self.series: list[list] = []
        self.snapshot_index = 0
        self.reschedule()
        self.wall_offset = 0.0       # wall seconds of the run before the last restart
        self._wall0 = time.perf_counter()
        # wall-time accounting (seconds) for lesph bench and the run summary
        self.timers = {"rhs": 0.0, "neighbours": 0.0, "step": 0.0}
        self.rhs_evals = 0
        self.mid_step_builds = 0
        # wait for the device before reading a timer (benchmarks on an asynchronous backend)
        self.sync_timers = False
        # the signal flags the loop looks at after every step (lesph run installs them)
        self.stop = None
        # the callbacks of the current run() (lesph.callbacks); a step lands on their times
        self.callbacks: list = []
        # the run whose checkpoint gives the initial state (lesph.init_from.Source; None: the
        # case's own); interpolated on rank 0 only, which deals the particles
        self.source = None

    @property
    def threads(self) -> int:
        return self.backend.threads

    @property
    def run_dir(self):
        return self.out.path if self.out is not None else None

    # ------------------------------------------------------------------ state and neighbours
    def initialise(self) -> None:
        """Initial particles from the case (host arrays, moved to the device; made on rank 0
        and dealt to the owners under MPI); first neighbour build (with reordering)."""
        if not self.decomposed:
            self.state = self._initial_particles().to(self.backend)
        else:
            full, err = None, None
            if self.comm.rank == 0:
                try:
                    p = self._initial_particles()
                    full = {f: getattr(p, f) for f in Particles.FIELDS}
                except ConfigError as e:     # a source run that does not fit: on every rank
                    err = e
            err = self.comm.bcast(err)
            if err is not None:
                raise err
            self.place(self.halo.distribute(full))
        if self.source is not None:
            self.t = self.source.t        # the clock goes on from the source's checkpoint
            self.motion_t0 = self.t
        self._rebuild()
        self.reschedule()
        steps = self.case_params.get("settle_steps", 0)
        if steps:
            from .settle import settle
            settle(self, steps)

    def _initial_particles(self) -> Particles:
        """The case's particles (host arrays), with the fluid's u and rho interpolated from
        :attr:`source` when the run starts from another run (:mod:`lesph.init_from`)."""
        p = self.case.particles(self.case_params, self.setup)
        if self.source is not None:
            from .init_from import interpolated
            p = interpolated(p, self.source)
        bodies = set(np.unique(p.body[p.kind == WALL]).tolist()) - {0}
        if bodies != set(self.motions):
            raise ConfigError(f"case {self.params['case']}: the wall bodies of its particles "
                              f"({sorted(bodies) or 'none'}) are not those motion() moves "
                              f"({sorted(self.motions) or 'none'})")
        if self.motions:
            # the moving walls start with their body's velocity at the run's first time
            t0 = self.source.t if self.source else 0.0
            moving = p.body > 0
            p.u[:, moving] = motion.rigid_velocity(
                motion.table(self.motions, t0, t0, self.setup.dim, self.nbody),
                p.x[:, moving], p.body[moving])
        return p

    def restart_clock(self) -> None:
        """t = 0, step 0, an empty time series and budget, fresh schedules and timers: the run
        starts again from the current state (after :func:`lesph.settle.settle`)."""
        self.t, self.step_count, self.dt, self.dt_limit = 0.0, 0, 0.0, ""
        self.series = []
        self.work[:] = 0.0
        self.q_filter = 0.0
        self.E0 = None
        self.timers = dict.fromkeys(self.timers, 0.0)
        self.rhs_evals = self.mid_step_builds = 0
        self._wall0 = time.perf_counter()
        self.reschedule()

    def place(self, owned: dict) -> None:
        """Under MPI: this rank's owned particles (host arrays by field name; with
        ``x_build``, the table is rebuilt from it as it was) arranged with their halo."""
        local = self.halo.arrange(owned)
        self.state = Particles.from_arrays(local)
        self.halo.x_mig = self.state.x.copy()
        if "x_build" in local:
            builds = self.nlist.builds
            self.nlist.build(local["x_build"], self.state.id)
            self.nlist.builds = builds

    def migrate(self) -> None:
        """Under MPI: every particle to the rank whose block holds it now, and a new halo
        (the neighbour table is the same, rebuilt from where it was built)."""
        k = self.halo.n_own
        owned = {f: getattr(self.state, f)[..., :k] for f in Particles.FIELDS}
        owned["x_build"] = self.nlist.x_build[..., :k]
        self.place(self.halo.migrate(owned))

    def gather(self, arrays: dict) -> dict | None:
        """Per-particle host arrays of the whole run: as they are on one process; under MPI
        every rank's owned part on rank 0, by particle id (None on other ranks)."""
        if not self.decomposed:
            return arrays
        return self.halo.gather(arrays, self.backend.to_host(self.state.id))

    def reschedule(self) -> None:
        """Output schedules from the current time and step (derived, never stored)."""
        self.snapshots = TimeSchedule(self.op["snapshot_every"], self.t)
        self.checkpoints = TimeSchedule(self.op["checkpoint_every"], self.t)
        self.checkpoint_steps = StepSchedule(self.op["checkpoint_every_steps"])
        self.series_steps = StepSchedule(self.op["series_every"])

    def _rebuild(self) -> None:
        """Neighbour rebuild at a step boundary, with physical reordering by cell (keeps the
        neighbours of i close to i in memory)."""
        t0 = time.perf_counter()
        if self.decomposed:
            # no reordering between migrations (it would renumber the halo), a migration
            # sorts the owned particles by cell
            self._halo_for_build(self.state.x)
            self.nlist.build(self.state.x, self.state.id)
        else:
            self.state.permute(self.nlist.reorder_and_build(self.state.x, self.state.id),
                               self.backend)
        if self.sync_timers:
            self.backend.synchronize()
        self.timers["neighbours"] += time.perf_counter() - t0

    def _table_lasts_step(self) -> bool:
        """Whether the neighbour table stays valid through the coming step, judged from the
        state and the last step's dt (:data:`LOOKAHEAD`); the same on every rank."""
        ahead = 0.0
        if self.dt > 0.0:
            ahead = LOOKAHEAD * self.halo.max_norm(self.state.u) * self.dt
        return self.nlist.valid(self.state.x, ahead)

    def _halo_for_build(self, x) -> None:
        """Under MPI, before a table is built on positions x: refuse the build if a particle
        has moved farther since the migration than the halo covers, and bring the halo's
        positions up to date."""
        why = self.halo.beyond_reach(self.nlist.max_displacement2(x, self.halo.x_mig))
        if why:
            raise BlowUp(f"blow-up at t = {self.t:.6g}, step {self.step_count}: {why}")
        self.halo.refresh(("x",), {"x": x})

    def _rhs(self, x, u, rho, table_checked=False, stage=0):
        t0 = time.perf_counter()
        if not table_checked and not self.nlist.valid(x):
            if self.decomposed:
                self._halo_for_build(x)
            self.nlist.build(x, self.state.id)
            self.mid_step_builds += 1
        if self.sync_timers:
            self.backend.synchronize()
        t1 = time.perf_counter()
        if self.motions:
            t_s = motion.stage_time(self.t, self._dt_step, RK4.C[stage])
            self.scheme.set_body_motion(motion.table(self.motions, t_s, self.motion_t0,
                                                     self.setup.dim, self.nbody))
        r = self.scheme.rhs(x, u, rho, self.state.m, self.nlist, kind=self.state.kind,
                            N=self.state.N, body=self.state.body,
                            stage=stage)
        if self.sync_timers:
            self.backend.synchronize()
        self.rhs_evals += 1
        self.timers["neighbours"] += t1 - t0
        self.timers["rhs"] += time.perf_counter() - t1
        return r

    def _stage_rhs(self, x, u, rho, stage):
        return self._rhs(x, u, rho, stage=stage)

    def _wrap(self, x) -> None:
        wrap(self.backend, self.setup.box, x)

    def choose_dt(self, rates) -> tuple[float, str]:
        if self.tp["dt"] > 0:
            return self.tp["dt"], "fixed"
        limits = self.scheme.dt_limits(self.state.u, rates, self.cfl)
        name = min(limits, key=limits.get)
        return limits[name], name

    def step(self) -> None:
        """One RK4 step (the first-stage rates also give the force limit of dt)."""
        t0 = time.perf_counter()
        if self.decomposed and self.halo.should_migrate(
                self.nlist.max_displacement2(self.state.x, self.halo.x_mig)):
            self.migrate()
        st = self.state
        fresh = not self._table_lasts_step()
        self.timers["neighbours"] += time.perf_counter() - t0
        if fresh:
            self._rebuild()
        k1 = self._rhs(st.x, st.u, st.rho, table_checked=True)
        dt, name = self.choose_dt(k1)
        t_end = self.tp["t_end"]
        if not dt > DT_COLLAPSE * t_end:
            raise BlowUp(f"time step collapsed at t = {self.t:.6g}, step {self.step_count}: "
                         f"dt = {dt:.3g} ({name} limit)")
        # land exactly on the next snapshot time and on t_end (run() moves the snapshot
        # schedule on after writing; a caller stepping by hand gets it moved here)
        if self.snapshots.next <= self.t:
            self.snapshots.advance(self.t)
        target, label = min((t_end, "t_end"), (self.snapshots.next, "snapshot"),
                            *((cb.next_t, "callback") for cb in self.callbacks))
        land = self.t + dt * (1 + TIME_TOL) >= target
        if land:
            dt = target - self.t
            name += "," + label
        self._dt_step = dt
        st.x, st.u, st.rho = self.integrator.step(st.x, st.u, st.rho, dt, self._stage_rhs,
                                                  self._wrap, first_rates=k1)
        if self.integrator.power is not None:
            self.work += dt * self.integrator.power
        self.step_count += 1
        self.t = target if land else self.t + dt
        self.dt, self.dt_limit = dt, name
        if self.scheme.filters_now(self.step_count):
            e = self.summary()
            self.scheme.after_step(self)
            e1 = self.summary()
            self.q_filter += (e["E_K"] + e["E_C"]) - (e1["E_K"] + e1["E_C"])
        else:
            self.scheme.after_step(self)
        self._check_health()
        if self.sync_timers:
            self.backend.synchronize()
        self.timers["step"] += time.perf_counter() - t0

    def _check_health(self) -> None:
        st = self.state
        bad = self.diagnostics.first_bad_particle(st.x, st.u, st.rho, st.id, self.setup.rho0,
                                                  self.params["numerics"]["rho_band"],
                                                  self.setup.box)
        if bad is not None:
            pid, x_i, why = bad
            raise BlowUp(f"blow-up at t = {self.t:.6g}, step {self.step_count}: particle id "
                         f"{pid} at x = {np.array2string(x_i, precision=4)}: {why}")

    # ------------------------------------------------------------------ diagnostics
    def summary(self) -> dict:
        st = self.state
        return self.diagnostics.summary(st.u, st.rho, st.m, self.setup.rho0, self.setup.c0,
                                        st.kind)

    def series_columns(self) -> list[str]:
        dims = "xyz"[: self.setup.dim]
        return SERIES_BASE + ["enstrophy"] + [f"P_{c}" for c in dims] + [
            "sum_m_abs_u", "u_max", "rho_min", "rho_max"] + list(budget.HEATS) + [
            "E_residual", "neighbour_builds", "wall_s"] + list(self.probes)

    @cached_property
    def probes(self) -> dict:
        """The case's probes, by series column: ("pressure", point), ("extent", axis, offset)
        [docs/physics.md §11.6], ("modes", wave vectors) [§9.4], ("force", region, axis,
        part) or ("moment", region, axis, part, centre) [§11.7,
        :func:`lesph.forces.force_columns`]; none unless the case defines
        ``probes(params, setup)``."""
        make = getattr(self.case, "probes", None)
        return probe_specs.check(make(self.case_params, self.setup), self.setup) \
            if make is not None else {}

    def probe_values(self) -> list[float]:
        """The probes' values in the current state (Pa for a pressure, m for an extent, J (J/m
        in 2D) for the energy of modes, N (N/m in 2D) for a force, N m (N m/m in 2D) for a
        moment)."""
        st, s, d = self.state, self.setup, self.diagnostics
        specs = [spec for spec in self.probes.values() if spec[0] in ("force", "moment")]
        forces = iter(wall_forces(self, specs) if specs else ())
        out = []
        for spec in self.probes.values():
            if spec[0] in ("force", "moment"):
                out.append(next(forces))
            elif spec[0] == "pressure":
                out.append(d.point_value(st.x, st.rho, st.m, st.kind, spec[1], s.rho0, s.c0,
                                            s.h))
            elif spec[0] == "velocity":
                out.append(d.point_value(st.x, st.rho, st.m, st.kind, spec[1], s.rho0, s.c0,
                                            s.h, u=st.u, axis=spec[2]))
            elif spec[0] == "modes":
                out.append(d.mode_energy(st.x, st.u, st.rho, st.m, st.kind, spec[1],
                                         s.box.volume))
            else:
                _, axis, offset = spec
                out.append(d.extent(st.x, st.kind, axis) + offset)
        return out

    def heats(self) -> dict[str, float]:
        """Q_X = -int P_X dt of the budget groups so far (J)  [docs/physics.md §7]."""
        return budget.heats(self.work, self.scheme.budget_terms, self.q_filter)

    def valid_table(self) -> None:
        # the next step would rebuild here too, so this keeps runs and restarts identical
        if not self._table_lasts_step():
            self._rebuild()

    def record(self) -> None:
        """Append a row to the time series (energies, momentum, enstrophy, heats)."""
        st = self.state
        self.valid_table()
        s = self.summary()
        if self.E0 is None:
            self.E0 = s["E_K"] + s["E_C"]
        Z = self.diagnostics.enstrophy(st.x, st.u, st.rho, st.m, self.nlist, self.setup.h,
                                       st.kind)
        # E_P: the potential energy of the fluid in the case's body force (0 without one)
        E_P = self.diagnostics.potential_energy(st.x, st.m, self.setup.body_force, st.kind) \
            if self.setup.g is not None else 0.0
        row = [self.t, self.step_count, self.dt, self.dt_limit or "-", s["E_K"], s["E_C"], E_P,
               Z]
        row += [s[f"P_{c}"] for c in "xyz"[: self.setup.dim]]
        row += [s["sum_m_abs_u"], s["u_max"], s["rho_min"], s["rho_max"]]
        if self.scheme.budget:
            Q = self.heats()
            row += [Q[k] for k in budget.HEATS]
            row += [budget.closure_residual(s["E_K"], s["E_C"], Q, self.E0)]
        else:
            row += [np.nan] * (len(budget.HEATS) + 1)
        row += [self.nlist.builds, self.wall()]
        row += self.probe_values()
        self.series.append(row)

    def fields(self) -> dict:
        """Per-particle fields of the current state for a snapshot, those of
        ``output.snapshot_fields`` (host arrays; the scheme's fields cost a right-hand side,
        skipped when none is chosen)."""
        st = self.state
        names = self.snapshot_names
        out = {k: v for k, v in self.state_fields().items() if k in names}
        if set(names) - set(out):
            self.valid_table()
            out |= {k: v for k, v in self.scheme.fields(
                st.x, st.u, st.rho, st.m, self.nlist, kind=st.kind, N=st.N,
                body=st.body).items() if k in names}
        return out

    @cached_property
    def snapshot_names(self) -> tuple[str, ...]:
        """The snapshots' fields from ``output.snapshot_fields`` (id and kind always), checked
        against those the state and the scheme have."""
        known = list(Particles.SNAPSHOT) + list(self.scheme.snapshot_components())
        text = self.op["snapshot_fields"].strip()
        if text == "all":
            return tuple(known)
        names = [f.strip() for f in text.split(",") if f.strip()]
        unknown = [f for f in names if f not in known]
        if unknown or not names:
            why = f"unknown field {unknown[0]!r}" if unknown else "no field"
            raise ConfigError(f"output.snapshot_fields: {why}; {self.params['scheme']} "
                              f"snapshots have {', '.join(known)} (or 'all')")
        return tuple(f for f in known if f in set(names) | {"id", "kind"})

    def state_fields(self) -> dict:
        """The integrated and constant per-particle fields but x, by snapshot name (host)."""
        be, st = self.backend, self.state
        return {name: be.to_host(getattr(st, f)) for name, f in Particles.SNAPSHOT.items()}

    def wall(self) -> float:
        """Wall seconds spent on this run, restarts included."""
        return self.wall_offset + time.perf_counter() - self._wall0

    def _interrupted(self, signum: int, written: bool):
        """Stop after a signal: checkpoint (unless this step just wrote one) and raise
        :class:`lesph.stop.Interrupted`."""
        path = None
        if self.out:
            path = self.out.write_checkpoint(self) if not written else (
                self.comm.bcast(self.out.checkpoint_paths()[-1] if self.comm.rank == 0
                                else None))
        raise Interrupted(signum, f"stopped by {SIGNAL_NAMES[signum]} at t = {self.t:.6g}, "
                                  f"step {self.step_count}", path)

    # ------------------------------------------------------------------ main loop
    def run(self, progress: bool = True, callbacks=()) -> None:
        """Advance to time.t_end (or time.max_steps), writing outputs on their schedules and
        calling the :class:`lesph.callbacks.Callback` s on theirs."""
        out = self.out
        self.callbacks = list(callbacks)
        for cb in self.callbacks:
            cb.start(self.t)
        self._wall0 = time.perf_counter()
        t_end, max_steps = self.tp["t_end"], self.tp["max_steps"]
        if self.step_count == 0 and not self.series:
            self.record()
            if out:
                out.write_snapshot(self)
                out.write_series(self)
        bar = Progress(self.t, t_end, self.op["log_every"],
                       enabled=progress and self.comm.rank == 0)
        eps = TIME_TOL * t_end
        wall_every = self.op["checkpoint_every_wall"]
        last_checkpoint = time.perf_counter()
        try:
            while self.t < t_end - eps and (max_steps == 0 or self.step_count < max_steps):
                try:
                    self.step()
                except BlowUp:
                    if out:
                        out.write_series(self)
                        out.write_snapshot(self, "blowup.vtp")
                    raise
                if self.series_steps.due(self.step_count):
                    self.record()
                checkpoint = (self.checkpoints.due(self.t, eps)
                              or self.checkpoint_steps.due(self.step_count))
                # the wall clock differs between ranks: any rank whose interval is up decides
                checkpoint |= self.comm.any(
                    wall_every > 0 and time.perf_counter() - last_checkpoint >= wall_every)
                if self.snapshots.due(self.t, eps):
                    if out:
                        out.write_snapshot(self)
                        if not checkpoint:          # a checkpoint writes the series itself
                            out.write_series(self)
                    self.snapshots.advance(self.t)
                if checkpoint:
                    self.checkpoints.advance(self.t)
                    if out:
                        out.write_checkpoint(self)
                    last_checkpoint = time.perf_counter()
                for cb in self.callbacks:
                    if cb.due(self, eps):
                        cb(self)
                bar.update(self.t, self.step_count, self.dt, self.dt_limit)
                signum = self.comm.max(self.stop.signum if self.stop is not None else 0)
                if signum:
                    self._interrupted(int(signum), written=checkpoint)
        finally:
            bar.close()
        if not self.series or self.series[-1][1] != self.step_count:
            self.record()
        if out:
            if not out.pvd.entries or out.pvd.entries[-1][0] < self.t:
                out.write_snapshot(self)
            out.write_checkpoint(self)
        for cb in self.callbacks:
            if cb.at_end and cb.last_step != self.step_count:
                cb(self)
