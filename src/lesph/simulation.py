"""The time loop: dt rule, neighbour maintenance, schedules (snapshots, checkpoints, time
series), blow-up detection, restart.

Run directory layout::

    RUN/params.toml           resolved parameters (a valid case file: ``lesph run RUN/params.toml``)
    RUN/versions.json         versions of lesph and its dependencies
    RUN/timeseries.csv        t, step, dt, binding dt limit, energies, momentum, max|u|, rho range
    RUN/particles.pvd         ParaView index of the snapshots
    RUN/particles/snap_NNNNN.vtp
    RUN/checkpoints/ckpt_SSSSSSSS.h5   HDF5 restart files (the last ``checkpoint_keep``)

Every file is written atomically (temporary name, then rename).
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from . import __version__, budget, diagnostics, io
from .backends import cpu
from .cases import CASES
from .config import ConfigError, dumps_toml
from .integrators import RK4
from .kernels import SUPPORT_Q
from .neighbours import NeighbourList
from .particles import Particles
from .progress import Progress
from .schemes import SCHEMES


class BlowUp(RuntimeError):
    """The run became unphysical (NaN/Inf, density out of band, particle lost)."""


class RunDirError(RuntimeError):
    """A run directory cannot be created, written or restarted from."""


SERIES_BASE = ["t", "step", "dt", "dt_limit", "E_K", "E_C"]
SERIES_INT = ("step", "neighbour_builds")

# a time step below this fraction of t_end means the run has stalled
DT_COLLAPSE = 1e-12


def next_time(t: float, every: float) -> float:
    """First multiple of ``every`` after t (inf when every <= 0); tolerant of round-off."""
    if every <= 0:
        return np.inf
    return (np.floor(t / every + 1e-9) + 1.0) * every


def step_of(path: Path) -> int:
    return int(path.stem.split("_")[1])


def versions() -> dict:
    import h5py
    import numba
    out = {"lesph": __version__, "python": sys.version.split()[0], "numpy": np.__version__,
           "numba": numba.__version__, "h5py": h5py.__version__,
           "platform": platform.platform()}
    try:
        import subprocess
        here = Path(__file__).resolve().parent
        r = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True,
                           text=True, timeout=5)
        if r.returncode == 0:
            out["git_commit"] = r.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return out


class Simulation:
    """One run: built from resolved parameters (see :func:`lesph.runconfig.resolve`)."""

    def __init__(self, params: dict, run_dir: str | os.PathLike | None = None):
        self.params = params
        self.case = CASES[params["case"]]
        self.case_params = params[params["case"]]
        self.setup = self.case.setup(self.case_params)
        self.scheme = SCHEMES[params["scheme"]](params[params["scheme"]], self.setup)
        self.scheme.budget = bool(params["numerics"]["energy_budget"])
        # int_0^t P_X dt per budget term, the Shepard-filter energy loss, and E_K + E_C at t=0
        self.work = np.zeros(len(self.scheme.BUDGET_TERMS))
        self.q_filter = 0.0
        self.E0 = None
        num = params["numerics"]
        self.threads = cpu.set_threads(num["threads"])
        self.nlist = NeighbourList(self.setup.box, SUPPORT_Q * self.setup.h,
                                   num["neighbour_skin"] * self.setup.dx)
        self.integrator = RK4()
        self.tp = params["time"]
        self.op = params["output"]
        self.cfl = {"acoustic": self.tp["cfl_acoustic"], "viscous": self.tp["cfl_viscous"],
                    "force": self.tp["cfl_force"]}
        self.run_dir = Path(run_dir) if run_dir is not None else None
        self.state: Particles | None = None
        self.t = 0.0
        self.step_count = 0
        self.dt = 0.0
        self.dt_limit = ""
        self.series: list[list] = []
        self.snapshot_index = 0
        self.next_snapshot = 0.0
        self.next_checkpoint = 0.0
        self.wall_offset = 0.0       # wall seconds of the run before the last restart
        self.pvd = None
        # wall-time accounting (seconds) for lesph bench and the run summary
        self.timers = {"rhs": 0.0, "neighbours": 0.0, "step": 0.0}
        self.rhs_evals = 0

    # ------------------------------------------------------------------ state and neighbours
    def initialise(self) -> None:
        """Initial particles from the case; first neighbour build (with reordering)."""
        self.state = self.case.particles(self.case_params, self.setup)
        self._rebuild()
        self._schedule()

    def _schedule(self) -> None:
        """Next snapshot and checkpoint times after the current time (derived, not stored)."""
        self.next_snapshot = next_time(self.t, self.op["snapshot_every"])
        self.next_checkpoint = next_time(self.t, self.op["checkpoint_every"])

    def _rebuild(self) -> None:
        """Neighbour rebuild at a step boundary, with physical reordering by cell (keeps the
        neighbours of i close to i in memory)."""
        t0 = time.perf_counter()
        self.state.permute(self.nlist.reorder_and_build(self.state.x))
        self.timers["neighbours"] += time.perf_counter() - t0

    def _rhs(self, x, u, rho, table_fresh=False):
        t0 = time.perf_counter()
        if not table_fresh and not self.nlist.valid(x):
            self.nlist.build(x)
        t1 = time.perf_counter()
        r = self.scheme.rhs(x, u, rho, self.state.m, self.nlist)
        self.rhs_evals += 1
        self.timers["neighbours"] += t1 - t0
        self.timers["rhs"] += time.perf_counter() - t1
        return r

    def _stage_rhs(self, x, u, rho, stage):
        return self._rhs(x, u, rho)

    def choose_dt(self, rates) -> tuple[float, str]:
        if self.tp["dt"] > 0:
            return self.tp["dt"], "fixed"
        limits = self.scheme.dt_limits(self.state.u, rates, self.cfl)
        name = min(limits, key=limits.get)
        return limits[name], name

    def step(self) -> None:
        """One RK4 step (the first-stage rates also give the force limit of dt)."""
        t0 = time.perf_counter()
        st = self.state
        fresh = not self.nlist.valid(st.x)
        if fresh:
            self._rebuild()
        k1 = self._rhs(st.x, st.u, st.rho, table_fresh=fresh)
        dt, name = self.choose_dt(k1)
        t_end = self.tp["t_end"]
        if not dt > DT_COLLAPSE * t_end:
            raise BlowUp(f"time step collapsed at t = {self.t:.6g}, step {self.step_count}: "
                         f"dt = {dt:.3g} ({name} limit)")
        # land exactly on the next snapshot time and on t_end (run() moves next_snapshot on
        # after writing; a caller stepping by hand gets it moved here)
        if self.next_snapshot <= self.t:
            self.next_snapshot = next_time(self.t, self.op["snapshot_every"])
        target, label = min((t_end, "t_end"), (self.next_snapshot, "snapshot"))
        land = self.t + dt * (1 + 1e-9) >= target
        if land:
            dt = target - self.t
            name += "," + label
        st.x, st.u, st.rho = self.integrator.step(st.x, st.u, st.rho, dt, self._stage_rhs,
                                                  self.setup.box.wrap, first_rates=k1)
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
        self.timers["step"] += time.perf_counter() - t0

    def _check_health(self) -> None:
        st = self.state
        i, why = diagnostics.first_bad_particle(st.x, st.u, st.rho, self.setup.rho0,
                                                self.params["numerics"]["rho_band"])
        if i is None:
            lost = self.setup.box.outside(st.x)
            if lost.size:
                i, why = int(lost[0]), "left the domain"
        if i is not None:
            raise BlowUp(f"blow-up at t = {self.t:.6g}, step {self.step_count}: particle "
                         f"{int(st.id[i])} at x = {np.array2string(st.x[:, i], precision=4)}: "
                         f"{why}")

    # ------------------------------------------------------------------ diagnostics
    def summary(self) -> dict:
        st = self.state
        return diagnostics.summary(st.u, st.rho, st.m, self.setup.rho0, self.setup.c0)

    def series_columns(self) -> list[str]:
        dims = "xyz"[: self.setup.dim]
        return SERIES_BASE + ["enstrophy"] + [f"P_{c}" for c in dims] + [
            "sum_m_abs_u", "u_max", "rho_min", "rho_max"] + list(budget.HEATS) + [
            "E_residual", "neighbour_builds", "wall_s"]

    def heats(self) -> dict[str, float]:
        """Q_X = -int P_X dt of the budget groups so far (J) [spec §9.1]."""
        return budget.heats(self.work, self.scheme.BUDGET_TERMS, self.q_filter)

    def record(self) -> None:
        st = self.state
        # the next step would rebuild here too, so this keeps runs and restarts identical
        if not self.nlist.valid(st.x):
            self._rebuild()
        s = self.summary()
        if self.E0 is None:
            self.E0 = s["E_K"] + s["E_C"]
        V = st.m / st.rho
        Z = diagnostics.enstrophy(diagnostics.vorticity(st.x, st.u, V, self.nlist, self.setup.h), V)
        row = [self.t, self.step_count, self.dt, self.dt_limit or "-", s["E_K"], s["E_C"], Z]
        row += [s[f"P_{c}"] for c in "xyz"[: self.setup.dim]]
        row += [s["sum_m_abs_u"], s["u_max"], s["rho_min"], s["rho_max"]]
        if self.scheme.budget:
            Q = self.heats()
            row += [Q[k] for k in budget.HEATS]
            row += [budget.closure_residual(s["E_K"], s["E_C"], Q, self.E0)]
        else:
            row += [np.nan] * (len(budget.HEATS) + 1)
        row += [self.nlist.builds, self.wall()]
        self.series.append(row)

    # ------------------------------------------------------------------ run directory
    def create_run_dir(self) -> None:
        d = self.run_dir
        if d is None:
            return
        if d.exists() and (not d.is_dir() or any(d.iterdir())):
            raise RunDirError(f"output directory {d} already exists and is not an empty "
                              f"directory; use another --out, or continue it with --restart {d}")
        try:
            (d / "particles").mkdir(parents=True, exist_ok=True)
            (d / "checkpoints").mkdir(exist_ok=True)
            io.atomic_write_text(d / "params.toml", dumps_toml(self.params))
            io.atomic_write_text(d / "versions.json", json.dumps(versions(), indent=2) + "\n")
        except OSError as e:
            raise RunDirError(f"output directory {d} is not writable: {e.strerror or e}") from None
        self.pvd = io.PVDIndex(d / "particles.pvd")

    def fields(self) -> dict:
        st = self.state
        out = {"velocity": st.u, "rho": st.rho, "m": st.m, "id": st.id}
        out.update(self.scheme.fields(st.x, st.u, st.rho, st.m, self.nlist))
        return out

    def write_snapshot(self, name: str | None = None) -> Path | None:
        if self.run_dir is None:
            return None
        if name is None:
            rel = f"particles/snap_{self.snapshot_index:05d}.vtp"
        else:
            rel = name
        path = self.run_dir / rel
        io.write_vtp(path, self.state.x, self.fields(), time=self.t)
        if name is None:
            self.pvd.add(self.t, rel)
            self.snapshot_index += 1
        return path

    def write_series(self) -> None:
        if self.run_dir is not None:
            io.write_csv(self.run_dir / "timeseries.csv", self.series_columns(), self.series)

    def wall(self) -> float:
        """Wall seconds spent on this run, restarts included."""
        return self.wall_offset + time.perf_counter() - self._wall0

    def checkpoint_paths(self) -> list[Path]:
        """Checkpoint files, oldest step first."""
        return sorted((self.run_dir / "checkpoints").glob("ckpt_*.h5"), key=step_of)

    def write_checkpoint(self) -> Path | None:
        if self.run_dir is None:
            return None
        self.write_series()
        st = self.state
        path = self.run_dir / "checkpoints" / f"ckpt_{self.step_count:08d}.h5"
        arrays = {"x": st.x, "u": st.u, "rho": st.rho, "m": st.m, "id": st.id,
                  "x_build": self.nlist.x_build, "budget_work": self.work}
        attrs = {"t": self.t, "step": self.step_count, "dt": self.dt, "dt_limit": self.dt_limit,
                 "snapshot_index": self.snapshot_index, "neighbour_builds": self.nlist.builds,
                 "n_series": len(self.series), "wall_s": self.wall(), "params": self.params,
                 "lesph": __version__, "q_filter": self.q_filter,
                 "E0": np.nan if self.E0 is None else self.E0}
        io.write_checkpoint(path, arrays, attrs)
        for old in self.checkpoint_paths()[: -self.op["checkpoint_keep"]]:
            if old != path:
                old.unlink(missing_ok=True)
        return path

    def load_checkpoint(self, path: Path) -> None:
        arrays, attrs = io.read_checkpoint(path)
        try:
            self.state = Particles(arrays["x"], arrays["u"], arrays["rho"], arrays["m"],
                                   arrays["id"])
            x_build = arrays["x_build"]
            self.t = float(attrs["t"])
            self.step_count = int(attrs["step"])
            self.dt = float(attrs["dt"])
            self.dt_limit = str(attrs["dt_limit"])
            self.snapshot_index = int(attrs["snapshot_index"])
            self.wall_offset = float(attrs["wall_s"])
            builds = int(attrs["neighbour_builds"])
            n_series = int(attrs["n_series"])
            saved_params = attrs["params"]
            work = arrays["budget_work"]
            q_filter = float(attrs["q_filter"])
            E0 = float(attrs["E0"])
            if work.shape != self.work.shape:
                raise ValueError(f"budget_work has shape {work.shape}, expected "
                                 f"{self.work.shape}")
        except (KeyError, ValueError, TypeError) as e:
            raise io.CheckpointError(f"checkpoint {path} is incomplete: {e}") from None
        changed = changed_keys(saved_params, self.params)
        if changed:
            raise RunDirError(f"cannot restart: {changed[0]} in params.toml differs from the "
                              f"checkpoint {path.name} (only time.t_end, time.max_steps, "
                              f"output.* and numerics.threads may change)")
        if self.state.dim != self.setup.dim:
            raise io.CheckpointError(f"checkpoint {path} is {self.state.dim}D, run is "
                                     f"{self.setup.dim}D")
        self.work, self.q_filter = work.copy(), q_filter
        self.E0 = None if np.isnan(E0) else E0
        self._schedule()
        # rebuild the neighbour table exactly as it was (same positions, same cell order), so
        # that a restarted run is bitwise identical to an uninterrupted one
        self.nlist.build(x_build)
        self.nlist.builds = builds
        csv = self.run_dir / "timeseries.csv"
        try:
            if csv.exists():
                _, rows = io.read_csv(csv)
                self.series = [self._typed_row(r) for r in rows[:n_series]]
            self.pvd = io.PVDIndex(self.run_dir / "particles.pvd")
            self.pvd.truncate_after(self.t)
        except (ValueError, IndexError) as e:
            raise RunDirError(f"cannot restart: {e}") from None

    def _typed_row(self, r):
        cols = self.series_columns()
        return [int(v) if c in SERIES_INT else v for c, v in zip(cols, r)]

    # ------------------------------------------------------------------ main loop
    def run(self, progress: bool = True) -> None:
        """Advance to time.t_end (or time.max_steps), writing outputs on their schedules."""
        self._wall0 = time.perf_counter()
        t_end, max_steps = self.tp["t_end"], self.tp["max_steps"]
        every_snap = self.op["snapshot_every"]
        every_ck, every_ck_steps = self.op["checkpoint_every"], self.op["checkpoint_every_steps"]
        if self.step_count == 0 and not self.series:
            self.record()
            self.write_snapshot()
            self.write_series()
        bar = Progress(self.t, t_end, self.op["log_every"], enabled=progress)
        eps = 1e-9 * t_end
        try:
            while self.t < t_end - eps and (max_steps == 0 or self.step_count < max_steps):
                try:
                    self.step()
                except BlowUp:
                    self.write_series()
                    if self.run_dir is not None:
                        self.write_snapshot("blowup.vtp")
                    raise
                if self.step_count % self.op["series_every"] == 0:
                    self.record()
                if self.t >= self.next_snapshot - eps:
                    self.write_snapshot()
                    self.next_snapshot = next_time(self.t, every_snap)
                    self.write_series()
                ck = self.t >= self.next_checkpoint - eps
                if every_ck_steps and self.step_count % every_ck_steps == 0:
                    ck = True
                if ck:
                    self.next_checkpoint = next_time(self.t, every_ck)
                    self.write_checkpoint()
                bar.update(self.t, self.step_count, self.dt, self.dt_limit)
        finally:
            bar.close()
        if not self.series or self.series[-1][1] != self.step_count:
            self.record()
        if self.pvd is not None and (not self.pvd.entries or self.pvd.entries[-1][0] < self.t):
            self.write_snapshot()
        self.write_checkpoint()


def start(params: dict, run_dir, progress=True) -> Simulation:
    """Create a run directory, initialise and run."""
    sim = Simulation(params, run_dir)
    sim.create_run_dir()
    sim.initialise()
    sim.run(progress=progress)
    return sim


# keys a restart may change: they do not alter the solution up to the restart point (thread count
# included: results are bitwise independent of it)
# settings a restart may change: the schedule, the output, and the numerics that leave the
# discretisation alone (the skin changes which pairs are listed beyond R, not the pairs used)
RESTART_OVERRIDABLE = ("time.t_end", "time.max_steps", "output.", "numerics.threads",
                       "numerics.neighbour_skin")


def overridable(key: str) -> bool:
    return any(key == o or (o.endswith(".") and key.startswith(o)) for o in RESTART_OVERRIDABLE)


def changed_keys(old: dict, new: dict, prefix: str = "") -> list[str]:
    """Dotted keys whose values differ between two parameter dicts, except restart-overridable
    ones."""
    out = []
    for k in sorted(set(old) | set(new)):
        key = prefix + k
        a, b = old.get(k), new.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            out += changed_keys(a, b, key + ".")
        elif a != b and not overridable(key):
            out.append(key)
    return out


def restart(run_dir, overrides: dict | None = None, progress=True) -> Simulation:
    """Continue the run in ``run_dir`` from its last readable checkpoint."""
    from .config import load_toml, set_dotted
    from .runconfig import resolve
    d = Path(run_dir)
    if not d.is_dir():
        raise RunDirError(f"cannot restart: run directory {d} does not exist")
    ptoml = d / "params.toml"
    if not ptoml.is_file():
        raise RunDirError(f"cannot restart: {d} has no params.toml (not a lesph run directory)")
    raw = load_toml(ptoml)
    for k, v in (overrides or {}).items():
        if not overridable(k):
            raise ConfigError(f"{k}: cannot be changed on restart (only time.t_end, "
                              f"time.max_steps, output.* and numerics.threads can)")
        set_dotted(raw, k, v)
    params = resolve(raw)
    sim = Simulation(params, d)
    cks = sim.checkpoint_paths() if (d / "checkpoints").is_dir() else []
    if not cks:
        raise RunDirError(f"cannot restart: {d} has no checkpoint in {d / 'checkpoints'}")
    errors, bad = [], []
    for ck in reversed(cks):
        try:
            sim.load_checkpoint(ck)
            break
        except io.CheckpointError as e:
            errors.append(str(e))
            bad.append(ck)
            print(f"lesph: warning: {e}; trying an older checkpoint", file=sys.stderr)
    else:
        raise RunDirError(f"cannot restart: no readable checkpoint in {d}: {errors[0]}")
    t_end = params["time"]["t_end"]
    if "time.t_end" in (overrides or {}) and t_end <= sim.t:
        raise ConfigError(f"time.t_end = {t_end:g} is not after the time of the checkpoint, "
                          f"t = {sim.t:g}")
    # unreadable newer checkpoints are kept aside (not deleted, not mistaken for the latest)
    for ck in bad:
        ck.rename(ck.with_name(ck.name + ".corrupt"))
    io.atomic_write_text(d / "params.toml", dumps_toml(params))
    sim.run(progress=progress)
    return sim
