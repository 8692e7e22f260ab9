"""The application layer: start a run, continue one, compile its kernels first (``lesph run``,
``lesph run --restart``, the study's runs and the tests' own).

It is the one place that puts a :class:`lesph.simulation.Simulation` and its
:class:`lesph.rundir.RunDir` together with the warm-up compile (:mod:`lesph.warm`), the disk
check (:mod:`lesph.pricing`) and the source run of ``--init-from`` (:mod:`lesph.init_from`);
the run directory only writes and reads files.
"""

from __future__ import annotations

import sys
from pathlib import Path

from . import io
from .config import ConfigError, dumps_toml
from .rundir import OVERRIDABLE_TEXT, RunDirError, overridable, writing


def _warm(params: dict) -> None:
    """Compile the run's kernels in a child process (:mod:`lesph.warm`); under MPI rank 0
    does it once while the others wait, then all load them from the cache."""
    from .parallel import comm
    from .warm import ensure
    c = comm()
    if c.rank == 0:
        ensure(params)
    c.barrier()


def start(params: dict, run_dir, progress=True, warm=False, stop=None, source=None,
          accepted=None, callbacks=()):
    """Create a run directory, initialise and run; returns the Simulation.  ``warm``: compile
    the kernels in a child process first (:mod:`lesph.warm`), as ``lesph run`` does; ``stop``:
    the :class:`lesph.stop.StopRequests` the time loop looks at; ``source``: the
    :class:`lesph.init_from.Source` (from :func:`lesph.init_from.read_source`) whose fluid's u
    and rho and time the run starts from; ``accepted(sim)``: called once every refusal is
    past (``lesph run`` prints its header there); ``callbacks``: the
    :class:`lesph.callbacks.Callback` s of the run."""
    from .simulation import Simulation
    sim = Simulation(params, run_dir)
    sim.stop = stop
    sim.source = source
    sim.out.check_new()
    if warm:
        _warm(params)
    # every refusal before anything is written: the interpolation refuses a source of another
    # geometry, the disk check outputs that would not fit (from the layout alone: no RHS)
    sim.initialise()
    from .pricing import check_disk
    check_disk(sim, run_dir)
    if accepted is not None:
        accepted(sim)
    sim.out.create(params)
    if sim.source is not None:
        from .init_from import RECORD
        record = dumps_toml(sim.source.record())
        path = sim.out.path / RECORD

        def write():
            with writing(path):
                io.atomic_write_text(path, record)
        sim.out.collective(write)
    sim.run(progress=progress, callbacks=callbacks)
    return sim


def restart(run_dir, overrides: dict | None = None, progress=True, warm=False, stop=None,
            callbacks=()):
    """Continue the run in ``run_dir`` from its last readable checkpoint (``warm``, ``stop``
    and ``callbacks`` as for :func:`start`)."""
    from .config import load_toml, set_dotted
    from .runconfig import resolve
    from .simulation import Simulation
    d = Path(run_dir)
    if not d.is_dir():
        raise RunDirError(f"cannot restart: run directory {d} does not exist")
    ptoml = d / "params.toml"
    if not ptoml.is_file():
        raise RunDirError(f"cannot restart: {d} has no params.toml (not a lesph run directory)")
    from .cases import load_run_case
    load_run_case(d)                          # a case-file run: its recorded copy of the file
    raw = load_toml(ptoml)
    for k, v in (overrides or {}).items():
        if not overridable(k):
            raise ConfigError(f"{k}: cannot be changed on restart (only {OVERRIDABLE_TEXT} can)")
        set_dotted(raw, k, v)
    params = resolve(raw)
    if warm:
        _warm(params)
    sim = Simulation(params, d)
    sim.stop = stop
    out = sim.out
    cks = out.checkpoint_paths() if (d / "checkpoints").is_dir() else []
    if not cks:
        raise RunDirError(f"cannot restart: {d} has no checkpoint in {d / 'checkpoints'}")
    errors, bad = [], []
    for ck in reversed(cks):
        try:
            out.load_checkpoint(sim, ck)
            break
        except io.CheckpointError as e:
            errors.append(str(e))
            bad.append(ck)
            if out.root:
                print(f"lesph: warning: {e}; trying an older checkpoint", file=sys.stderr)
    else:
        raise RunDirError(f"cannot restart: no readable checkpoint in {d}: {errors[0]}")
    t_end = params["time"]["t_end"]
    if "time.t_end" in (overrides or {}) and t_end <= sim.t:
        raise ConfigError(f"time.t_end = {t_end:g} is not after the time of the checkpoint, "
                          f"t = {sim.t:g}")
    def keep_aside():
        # unreadable newer checkpoints are kept aside (not deleted, not mistaken for the
        # latest)
        for ck in bad:
            with writing(ck):
                ck.rename(ck.with_name(ck.name + ".corrupt"))
        with writing(d / "params.toml"):
            io.atomic_write_text(d / "params.toml", dumps_toml(params))
    out.collective(keep_aside)
    sim.run(progress=progress, callbacks=callbacks)
    return sim
