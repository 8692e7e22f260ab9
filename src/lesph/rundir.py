"""The run directory: creation, snapshots, time series, checkpoints, and reading them back for a
restart (:mod:`lesph.app` starts and continues runs).

Layout::

    RUN/params.toml           resolved parameters (a valid case file: ``lesph run RUN/params.toml``)
    RUN/versions.json         versions of lesph and its dependencies
    RUN/timeseries.csv        t, step, dt, binding dt limit, energies, momentum, max|u|, rho range,
                              heats of the energy budget
    RUN/particles.pvd         ParaView index of the snapshots
    RUN/particles/snap_NNNNN.vtp    (under MPI: snap_NNNNN.pvtp, pieces in snap_NNNNN/)
    RUN/checkpoints/ckpt_SSSSSSSS.h5   HDF5 restart files (the last ``checkpoint_keep``)

Every file is written atomically (temporary name, then rename).  A write that fails (a full
disk, a quota, a vanished directory) raises :class:`OutputError` naming the file: nothing is
left under a final name half-written, and the previous snapshot and checkpoint stay readable.  A restart continues bitwise
identically to a run that was never stopped: the checkpoint holds the state and the positions the
neighbour table was last built from, and the table is rebuilt from those.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import platform
import sys
from pathlib import Path

import numpy as np

from . import io
from .version import __version__
from .config import ConfigError, dumps_toml
from .particles import Particles


class RunDirError(RuntimeError):
    """A run directory cannot be created, written or restarted from."""


class OutputError(RuntimeError):
    """An output file of a running simulation could not be written (one-line message)."""


def reason(e: BaseException) -> str:
    """A one-line reason for a failed write: the OS's words for its error number."""
    if isinstance(e, OSError) and e.errno is not None:
        return os.strerror(e.errno)
    text = " ".join(str(e).split())
    # h5py reports a failed write of the file object it writes through in its own words
    if "No space left" in text:
        return os.strerror(errno.ENOSPC)
    return text or type(e).__name__


@contextlib.contextmanager
def writing(path):
    """Turn any failure of the write of ``path`` into :class:`OutputError`."""
    try:
        yield
    except (OSError, RuntimeError) as e:   # h5py raises RuntimeError for some failed writes
        if isinstance(e, OutputError):
            raise
        raise OutputError(f"cannot write {path}: {reason(e)}") from None


def step_of(path: Path) -> int:
    return int(path.stem.split("_")[1])


def versions() -> dict:
    """Versions of lesph, Python and the dependencies, the platform and the git commit."""
    import h5py
    import numba
    out = {"lesph": __version__, "python": sys.version.split()[0], "numpy": np.__version__,
           "numba": numba.__version__, "h5py": h5py.__version__,
           "platform": platform.platform()}
    from .version import git_commit
    commit = git_commit()
    if commit:
        out["git_commit"] = commit
    return out


class _Shadow(io.PVDIndex):
    """The .pvd index as the ranks other than 0 keep it: in memory, never written."""

    def _write(self) -> None:
        pass


class RunDir:
    """The outputs of one :class:`lesph.simulation.Simulation` in the directory ``path``.

    Under MPI (``comm`` of several ranks, or of one started by mpiexec) every method is called
    by all ranks together: the fields are gathered on rank 0, rank 0 writes, and a failure
    there is raised on every rank (:meth:`collective`), so that all stop with the same line."""

    def __init__(self, path, comm=None):
        from .parallel import SerialComm
        self.path = Path(path)
        self.comm = comm or SerialComm()
        self.root = self.comm.rank == 0
        self.pvd: io.PVDIndex | None = None

    def collective(self, fn):
        """fn() on rank 0; every rank returns its result or raises its lesph error."""
        result, err = None, None
        if self.root:
            try:
                result = fn()
            except (OutputError, RunDirError, ConfigError, io.CheckpointError) as e:
                err = e
        if self.comm.parallel:
            result, err = self.comm.bcast((result, err))
        if err is not None:
            raise err
        return result

    def _index(self) -> io.PVDIndex:
        path = self.path / "particles.pvd"
        return io.PVDIndex(path) if self.root else _Shadow(path)

    def create(self, params: dict) -> None:
        """Make the directory (it must not exist or be empty) with params.toml and
        versions.json."""
        self.collective(lambda: self._create(params))
        self.pvd = self._index()

    def check_new(self) -> None:
        """Refuse a directory that exists and is not empty (before anything is compiled or
        written)."""
        self.collective(self._check_new)

    def _check_new(self) -> None:
        d = self.path
        if d.exists() and (not d.is_dir() or any(d.iterdir())):
            raise RunDirError(f"output directory {d} already exists and is not an empty "
                              f"directory; use another --out, or continue it with --restart {d}")
        # the nearest existing ancestor must be a directory we may write into (the mkdir of
        # _create would fail later, after the kernels are compiled)
        up = d if d.exists() else next((p for p in d.absolute().parents if p.exists()), None)
        if up is not None and (not up.is_dir() or not os.access(up, os.W_OK | os.X_OK)):
            why = "is not a directory" if not up.is_dir() else "is not writable"
            raise RunDirError(f"output directory {d} is not writable: {up} {why}")

    def _create(self, params: dict) -> None:
        d = self.path
        self._check_new()
        try:
            (d / "particles").mkdir(parents=True, exist_ok=True)
            (d / "checkpoints").mkdir(exist_ok=True)
            io.atomic_write_text(d / "params.toml", dumps_toml(params))
            io.atomic_write_text(d / "versions.json", json.dumps(versions(), indent=2) + "\n")
            from .cases import get, record_case
            record_case(get(params["case"]), d)
        except OSError as e:
            raise RunDirError(f"output directory {d} is not writable: {e.strerror or e}") from None

    # ------------------------------------------------------------------ outputs
    def write_snapshot(self, sim, name: str | None = None) -> Path:
        """The current particles as a .vtp, indexed in particles.pvd; ``name`` (e.g.
        "blowup.vtp") writes an unindexed file with the state fields only."""
        be = sim.backend
        if name is None:
            rel = f"particles/snap_{sim.snapshot_index:05d}.vtp"
            fields = sim.fields()
            if sim.decomposed:
                return self._write_pieces(sim, fields)
        else:
            rel = name
            fields = sim.state_fields()
        path = self.path / rel
        every = sim.gather(fields | {"_points": be.to_host(sim.state.x)})

        def write():
            points = every.pop("_points")
            with writing(path):
                # a blow-up file keeps every digit: it is for finding what went wrong
                io.write_vtp(path, points, every, time=sim.t,
                             precision=sim.op["snapshot_precision"] if name is None
                             else "float64")
            if name is None:
                with writing(self.pvd.path):
                    self.pvd.add(sim.t, rel)
        self.collective(write)
        if name is None:
            if not self.root:
                self.pvd.add(sim.t, rel)
            sim.snapshot_index += 1
        return path

    def _write_pieces(self, sim, fields: dict) -> Path:
        """Under MPI: each rank writes its owned particles as one piece,
        ``particles/snap_NNNNN/piece_RRRR.vtp``, and rank 0 the index ``snap_NNNNN.pvtp`` that
        particles.pvd lists (measured 2.8x faster than gathering one .vtp on rank 0 at
        N = 1.44 M on 2 ranks, docs/parallel.md; ParaView and lesph report read it as one)."""
        c, k = sim.comm, sim.snapshot_index
        folder = f"particles/snap_{k:05d}"
        rel = f"{folder}.pvtp"
        n = sim.halo.n_own
        mine = {name: np.asarray(v)[..., :n] for name, v in fields.items()}
        piece = self.path / folder / f"piece_{c.rank:04d}.vtp"
        err = None
        try:
            with writing(piece):
                piece.parent.mkdir(parents=True, exist_ok=True)
                io.write_vtp(piece, sim.backend.to_host(sim.state.x)[:, :n], mine, time=sim.t,
                             precision=sim.op["snapshot_precision"])
        except OutputError as e:
            err = e
        failed = [e for e in c.allgather(err) if e is not None]
        if failed:
            raise failed[0]

        def index():
            # pieces left by an earlier run of this snapshot on more ranks
            for old in (self.path / folder).glob("piece_*.vtp"):
                if int(old.stem.split("_")[1]) >= c.size:
                    old.unlink(missing_ok=True)
            with writing(self.path / rel):
                io.write_pvtp(self.path / rel, [f"snap_{k:05d}/piece_{r:04d}.vtp"
                                                for r in range(c.size)], mine, sim.setup.dim,
                              time=sim.t, precision=sim.op["snapshot_precision"])
            with writing(self.pvd.path):
                self.pvd.add(sim.t, rel)
        self.collective(index)
        if not self.root:
            self.pvd.add(sim.t, rel)
        sim.snapshot_index += 1
        return self.path / rel

    def write_series(self, sim) -> None:
        path = self.path / "timeseries.csv"

        def write():
            with writing(path):
                io.write_csv(path, sim.series_columns(), sim.series)
        self.collective(write)

    def checkpoint_paths(self) -> list[Path]:
        """Checkpoint files, oldest step first."""
        return sorted((self.path / "checkpoints").glob("ckpt_*.h5"), key=step_of)

    def write_checkpoint(self, sim) -> Path:
        """State, neighbour-build positions, budget integrals and clocks; keeps the last
        ``output.checkpoint_keep`` checkpoints."""
        self.write_series(sim)
        be = sim.backend
        st = sim.state
        path = self.path / "checkpoints" / f"ckpt_{sim.step_count:08d}.h5"
        arrays = sim.gather({f: be.to_host(getattr(st, f))
                             for f in Particles.stored(sim.setup.walls)}
                            | {"x_build": be.to_host(sim.nlist.x_build)})
        attrs = {"t": sim.t, "step": sim.step_count, "dt": sim.dt, "dt_limit": sim.dt_limit,
                 "snapshot_index": sim.snapshot_index, "neighbour_builds": sim.nlist.builds,
                 "n_series": len(sim.series), "wall_s": sim.wall(), "params": sim.params,
                 "lesph": __version__, "q_filter": sim.q_filter, "motion_t0": sim.motion_t0,
                 # provenance only: a checkpoint continues on any number of ranks
                 "mpi_ranks": sim.comm.size if sim.decomposed else 0,
                 "migrations": sim.halo.migrations if sim.decomposed else 0,
                 "E0": np.nan if sim.E0 is None else sim.E0}
        def write():
            with writing(path):
                io.write_checkpoint(path, arrays | {"budget_work": sim.work}, attrs)
            for old in self.checkpoint_paths()[: -sim.op["checkpoint_keep"]]:
                if old != path:
                    old.unlink(missing_ok=True)
        self.collective(write)
        return path

    # ------------------------------------------------------------------ restart
    def load_checkpoint(self, sim, path: Path) -> None:
        """Put the run ``sim`` in the state of checkpoint ``path`` (table, series, .pvd too);
        under MPI rank 0 reads it and deals the particles to their owners, so that a run may
        continue on any number of ranks."""
        arrays = None

        def read():
            nonlocal arrays
            arrays, attrs = io.read_checkpoint(path)
            if "id" in arrays and "kind" not in arrays:      # written before walls existed
                arrays["kind"] = np.zeros_like(arrays["id"])
            return self._check(sim, path, arrays, attrs)
        scalars = self.collective(read)
        t, step, dt, dt_limit, snapshot_index, wall_offset, builds, n_series, work, q_filter, \
            E0, motion_t0 = scalars
        be = sim.backend
        if sim.decomposed:
            sim.place(sim.halo.distribute(
                None if arrays is None else
                {k: arrays[k] for k in Particles.stored(sim.setup.walls) + ("x_build",)}))
        else:
            sim.state = Particles.from_arrays(arrays).to(be)
            # rebuild the neighbour table exactly as it was (same positions, same cell
            # order), so that a restarted run is bitwise identical to an uninterrupted one
            sim.nlist.build(be.to_device(arrays["x_build"]), sim.state.id)
        sim.nlist.builds = builds
        sim.t, sim.step_count, sim.dt, sim.dt_limit = t, step, dt, dt_limit
        sim.snapshot_index, sim.wall_offset = snapshot_index, wall_offset
        sim.work, sim.q_filter, sim.motion_t0 = work.copy(), q_filter, motion_t0
        sim.E0 = None if np.isnan(E0) else E0
        sim.reschedule()
        csv = self.path / "timeseries.csv"
        try:
            if csv.exists():
                have, rows = io.read_csv(csv)
                cols = sim.series_columns()
                # by name: a series of an earlier lesph lacks the newer columns (E_P, Q_g),
                # which are NaN in its rows
                where = [have.index(c) if c in have else -1 for c in cols]
                sim.series = [[(int(r[k]) if c in SERIES_INT else r[k]) if k >= 0 else np.nan
                               for c, k in zip(cols, where)] for r in rows[:n_series]]
            self.pvd = self._index()

            def truncate():
                with writing(self.pvd.path):
                    self.pvd.truncate_after(sim.t)
            if self.root:
                truncate()
            else:
                self.pvd.truncate_after(sim.t)
        except (ValueError, IndexError) as e:
            raise RunDirError(f"cannot restart: {e}") from None

    @staticmethod
    def _check(sim, path: Path, arrays: dict, attrs: dict) -> tuple:
        """The scalars of a checkpoint read on rank 0, after checking it fits the run."""
        try:
            if sim.setup.walls and ("N" not in arrays or "body" not in arrays):
                raise RunDirError(f"cannot restart from {path}: it has no wall normals "
                                  f"(written by an earlier lesph); start the run again")
            state = Particles.from_arrays(arrays)
            x_build = arrays["x_build"]
            t = float(attrs["t"])
            step = int(attrs["step"])
            dt = float(attrs["dt"])
            dt_limit = str(attrs["dt_limit"])
            snapshot_index = int(attrs["snapshot_index"])
            wall_offset = float(attrs["wall_s"])
            builds = int(attrs["neighbour_builds"])
            n_series = int(attrs["n_series"])
            saved_params = attrs["params"]
            work = arrays["budget_work"]
            q_filter = float(attrs["q_filter"])
            E0 = float(attrs["E0"])
            # the time the moving bodies' particles were given at (absent before rotations)
            motion_t0 = float(attrs.get("motion_t0", 0.0))
            if work.shape != sim.work.shape:
                raise ValueError(f"budget_work has shape {work.shape}, expected "
                                 f"{sim.work.shape}")
        except (KeyError, ValueError, TypeError) as e:
            raise io.CheckpointError(f"checkpoint {path} is incomplete: {e}") from None
        changed = changed_keys(saved_params, sim.params)
        if changed:
            raise RunDirError(f"cannot restart: {changed[0]} in params.toml differs from the "
                              f"checkpoint {path.name} (only {OVERRIDABLE_TEXT} may change)")
        if state.dim != sim.setup.dim:
            raise io.CheckpointError(f"checkpoint {path} is {state.dim}D, run is "
                                     f"{sim.setup.dim}D")
        if x_build.shape != state.x.shape:
            raise io.CheckpointError(f"checkpoint {path} is incomplete: x_build has shape "
                                     f"{x_build.shape}, x {state.x.shape}")
        return (t, step, dt, dt_limit, snapshot_index, wall_offset, builds, n_series, work,
                q_filter, E0, motion_t0)


SERIES_INT = ("step", "neighbour_builds")

# settings a restart may change: the schedule, the output, and the numerics that leave the
# solution alone (the thread count: results are bitwise independent of it; the skin changes
# which pairs are listed beyond R, not the pairs used; the backend changes the round-off only,
# docs/numerics.md "CPU and GPU")
RESTART_OVERRIDABLE = ("time.t_end", "time.max_steps", "output.", "numerics.threads",
                       "numerics.backend", "numerics.neighbour_skin")
OVERRIDABLE_TEXT = (", ".join(o + "*" if o.endswith(".") else o for o in RESTART_OVERRIDABLE[:-1])
                    + " and " + RESTART_OVERRIDABLE[-1])


def overridable(key: str) -> bool:
    return any(key == o or (o.endswith(".") and key.startswith(o)) for o in RESTART_OVERRIDABLE)


def changed_keys(old: dict, new: dict) -> list[str]:
    """Dotted keys whose values differ between two parameter dicts, except restart-overridable
    ones.  A key that ``old`` lacks (written before the parameter existed) and ``new`` has at
    its default is not a change: a parameter is added with the default that keeps the former
    behaviour."""
    from .runconfig import resolve
    return _changed(old, new, resolve({"case": new["case"], "scheme": new["scheme"]}), "")


def _changed(old: dict, new: dict, default: dict, prefix: str) -> list[str]:
    out = []
    for k in sorted(set(old) | set(new)):
        key = prefix + k
        a, b, d = old.get(k), new.get(k), default.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _changed(a, b, d if isinstance(d, dict) else {}, key + ".")
        elif k not in old and k in default and b == d:
            continue
        elif a != b and not overridable(key):
            out.append(key)
    return out
