"""``lesph study``: the seed's decaying-turbulence matrix as one resumable command.

    lesph study headway-fig1 --L-dx 150 300          # Re = 1e4 spectra, three schemes
    lesph study headway-fig3 --L-dx 300 --jobs 2     # budgets of QL-delta-LES at Re 1e4, 1e6
    lesph study headway-fig3 --vary ql_delta_les.sgs_model=smagorinsky,wale,vreman

A study is a matrix scheme x Re x L/dx x seed of ``decaying_turbulence`` runs, and x the values
of each ``--vary SCHEME.KEY=V1,V2,...`` for that scheme's runs.  Each run lives in
``OUT/runs/<scheme>_Re<Re>_Ldx<L/dx>_seed<seed>`` (``<scheme>+<key>-<value>`` where a varied key
is not at its default, so the default's run is the plain one) (its own params.toml, time series,
snapshots, checkpoints, and ``run.log``), so a study is resumed by running the same command
again: finished runs are reused, interrupted ones continue from their checkpoint, and a run
directory whose physics differs from what is asked is an error (never overwritten).  Each run is
a separate ``lesph run`` process (a blow-up or a crash stops that run only).  The figures and
``OUT/summary_<preset>.md`` are then written by :func:`lesph.report.report`; ``lesph report``
redraws them from run directories alone.
"""

from __future__ import annotations

import subprocess
import sys
import time
from itertools import product
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from . import report
from .config import ConfigError, format_value, load_toml
from .runconfig import resolve
from .rundir import changed_keys
from .warm import serial_env

SCHEMES3 = ("sps", "delta_les", "ql_delta_les")

# a run of the matrix checkpoints at least this often in wall-clock seconds besides its
# simulated-time schedule, so that a lost machine or a SIGKILL costs minutes, not hours
CHECKPOINT_WALL = 900.0

# the seed's four figures [Headway §3]; resolutions come from the command line
PRESETS = {
    "headway-fig1": {"doc": "energy spectra at Re = 1e4, three schemes (seed Fig. 1)",
                     "schemes": SCHEMES3, "Re": (1e4,), "figures": ("spectra", "histories")},
    "headway-fig2": {"doc": "energy spectra at Re = 1e6, three schemes (seed Fig. 2)",
                     "schemes": SCHEMES3, "Re": (1e6,), "figures": ("spectra", "histories")},
    "headway-fig3": {"doc": "heats Q_nu, Q_T, Q_delta of QL-delta-LES-SPH at Re = 1e4 and 1e6 "
                     "(seed Fig. 3)", "schemes": ("ql_delta_les",), "Re": (1e4, 1e6),
                     "figures": ("budget", "histories")},
    "headway-fig4": {"doc": "pressure fields, three schemes, Re = 1e4 and 1e6 (seed Fig. 4)",
                     "schemes": SCHEMES3, "Re": (1e4, 1e6), "figures": ("pressure",)},
    "headway": {"doc": "all of the above: three schemes, Re = 1e4 and 1e6, every figure",
                "schemes": SCHEMES3, "Re": (1e4, 1e6), "figures": report.FIGURES},
}


class StudyError(RuntimeError):
    """A study cannot proceed (bad arguments, a run directory that does not match)."""


@dataclass(frozen=True)
class Point:
    scheme: str
    Re: float
    L_dx: int
    seed: int
    # (key, value) of the scheme's section that differ from its defaults (--vary)
    over: tuple = ()

    @property
    def name(self) -> str:
        tag = "".join(f"+{k}-{v}" for k, v in self.over)
        return f"{self.scheme}{tag}_Re{self.Re:.0e}_Ldx{self.L_dx}_seed{self.seed}"

    def raw(self, t_end: float, threads: int) -> dict:
        raw = {"case": "decaying_turbulence", "scheme": self.scheme,
               "decaying_turbulence": {"Re": self.Re, "L_dx": self.L_dx, "seed": self.seed},
               "time": {"t_end": t_end}, "numerics": {"threads": threads},
               "output": {"checkpoint_every_wall": CHECKPOINT_WALL}}
        if self.over:
            raw[self.scheme] = dict(self.over)
        return raw


def parse_vary(items, schemes) -> dict[str, list[tuple[str, list]]]:
    """``--vary SCHEME.KEY=V1,V2,...`` items -> {scheme: [(key, [checked values])]}; a key of a
    scheme the study does not run, an unknown key or a bad value is a StudyError."""
    from .config import parse_override
    from .schemes import SCHEMES
    out: dict[str, list] = {}
    for item in items:
        key, text = item.split("=", 1) if "=" in item else (item, "")
        scheme, _, name = key.partition(".")
        if scheme not in schemes:
            raise StudyError(f"--vary {item}: {scheme!r} is not a scheme of this study "
                             f"({', '.join(schemes)})")
        spec = SCHEMES[scheme].PARAMS.get(name)
        if spec is None:
            raise StudyError(f"--vary {item}: {scheme} has no key {name!r}; its keys: "
                             f"{', '.join(SCHEMES[scheme].PARAMS)}")
        if not text:
            raise StudyError(f"--vary {item}: expected {key}=V1,V2,...")
        try:
            values = [spec.check(key, parse_override(f"{key}={v}")[1]) for v in text.split(",")]
        except ConfigError as e:
            raise StudyError(f"--vary {item}: {e}") from None
        out.setdefault(scheme, []).append((name, list(dict.fromkeys(values))))
    return out


def points(preset: str, L_dx, seeds, schemes=None, Re=None, vary=()) -> list[Point]:
    if preset not in PRESETS:
        raise StudyError(f"unknown preset {preset!r}; presets: {', '.join(PRESETS)}")
    pr = PRESETS[preset]
    schemes = tuple(schemes or pr["schemes"])
    Re = tuple(Re or pr["Re"])
    if not L_dx:
        raise StudyError("give at least one resolution with --L-dx")
    varied = parse_vary(vary, schemes)
    from .schemes import SCHEMES

    def variants(s):
        keys = varied.get(s, [])
        for combo in product(*[v for _, v in keys]):
            yield tuple((k, v) for (k, _), v in zip(keys, combo)
                        if v != SCHEMES[s].PARAMS[k].default)
    # cheapest first, so that results arrive early
    return [Point(s, float(r), int(n), int(k), o) for n in sorted(L_dx) for k in seeds
            for r in Re for s in schemes for o in variants(s)]


def status(d: Path, params: dict) -> str:
    """'new', 'done', 'partial' (has a checkpoint) or 'stale' (started, no checkpoint)."""
    if not (d / "params.toml").exists():
        return "new"
    old = load_toml(d / "params.toml")
    diff = changed_keys(old, params)
    if diff:
        raise StudyError(f"{d} exists with different parameters ({diff[0]}: "
                         f"{_get(old, diff[0])!r} there, {_get(params, diff[0])!r} asked); "
                         f"remove it or use another --out")
    try:
        t = report.read_series(d / "timeseries.csv")["t"][-1]
    except (OSError, report.ReportError, KeyError):
        t = -1.0
    if t >= params["time"]["t_end"] * (1 - 1e-9):
        return "done"
    if any((d / "checkpoints").glob("ckpt_*.h5")):
        return "partial"
    return "stale"


def _get(d: dict, dotted: str):
    for k in dotted.split("."):
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def run_point(p: Point, st: str, root: Path, t_end: float, threads: int,
              log=print) -> tuple[str, float]:
    """Run (or resume) one point of :func:`status` ``st`` ('new', 'partial' or 'done') in its
    own ``lesph run`` process; returns (outcome, wall s)."""
    d = root / p.name
    if st == "done":
        return "reused", 0.0
    # not --quiet: the run log gets a progress line every output.log_every wall seconds
    base = [sys.executable, "-m", "lesph.cli", "run"]
    if st == "partial":
        cmd = base + ["--restart", str(d), "--set", f"time.t_end={t_end!r}",
                      "--set", f"numerics.threads={threads}",
                      "--set", f"output.checkpoint_every_wall={CHECKPOINT_WALL!r}"]
    else:
        cmd = base + ["decaying_turbulence", "--out", str(d)]
        for k, v in (("scheme", p.scheme), ("decaying_turbulence.Re", repr(p.Re)),
                     ("decaying_turbulence.L_dx", p.L_dx), ("decaying_turbulence.seed", p.seed),
                     ("time.t_end", repr(t_end)), ("numerics.threads", threads),
                     ("output.checkpoint_every_wall", repr(CHECKPOINT_WALL)),
                     *((f"{p.scheme}.{k}", format_value(v)) for k, v in p.over)):
            cmd += ["--set", f"{k}={v}"]
    log(f"lesph study: {'continuing' if st == 'partial' else 'starting'} {p.name}")
    t0 = time.time()
    root.mkdir(parents=True, exist_ok=True)
    with open(root / f"{p.name}.log", "a") as f:
        f.write(" ".join(cmd) + "\n")
        f.flush()
        # a plain process, even when the study itself was started by mpiexec
        rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT,
                            env=serial_env()).returncode
    wall = time.time() - t0
    outcome = "ran" if rc == 0 else f"failed (exit {rc}, see {root / (p.name + '.log')})"
    log(f"lesph study: {p.name}: {outcome} in {wall:.0f} s")
    return outcome, wall


def _dry_run(pts, states, root: Path, t_end: float, threads: int, log) -> int:
    """Each run's state and price (:mod:`lesph.pricing`: a few calibration steps of each run
    that is not done; a partial one is priced for what is left after its last series row),
    and the totals."""
    from .pricing import describe, duration, free_bytes, price, size
    from .warm import ensure
    wall, disk = 0.0, 0
    for p in pts:
        st = states[p]
        if st == "done":
            log(f"{p.name}: done")
            continue
        params = resolve(p.raw(t_end, threads))
        ensure(params)
        pr = price(params)
        left = 1.0
        if st == "partial":
            t = report.read_series(root / p.name / "timeseries.csv")["t"][-1]
            left = max(0.0, (t_end - t) / t_end)
        wall += (pr.wall_s or 0.0) * left
        disk += pr.outputs.total * (left if st == "partial" else 1.0)
        what = "new" if st == "new" else f"partial, {100 * (1 - left):.0f} % done"
        log(f"{p.name}: {what}: {describe(pr)}")
    where, free = free_bytes(root)
    log(f"lesph study: left to run: ~{duration(wall)}, {size(disk)} of disk "
        f"({size(free)} free under {where})")
    return 0


def study(preset: str, L_dx, out="study", seeds=(1,), schemes=None, Re=None, t_end=5.0,
          jobs=1, threads=0, dry_run=False, times=None, pressure_times=None,
          references=(), log=print, command="", vary=()) -> int:
    """Run the matrix, then report.  Returns 0 if every run finished, 1 otherwise."""
    if jobs < 1:
        raise StudyError(f"--jobs {jobs}: at least 1")
    pts = points(preset, L_dx, seeds, schemes, Re, vary)
    root = Path(out) / "runs"
    states = {}
    for p in pts:                         # check every point before starting any run
        try:
            params = resolve(p.raw(t_end, threads))
        except ConfigError as e:
            raise StudyError(f"{p.name}: {e}") from None
        states[p] = status(root / p.name, params)         # refuses a mismatching directory
    if dry_run:
        return _dry_run(pts, states, root, t_end, threads, log)
    for p in pts:
        if states[p] == "stale":
            raise StudyError(f"{root / p.name} was started but has no checkpoint to continue "
                             f"from; remove it")
    with ThreadPoolExecutor(jobs) as pool:
        results = list(pool.map(
            lambda p: (p, *run_point(p, states[p], root, t_end, threads, log)), pts))
    failed = [p for p, outcome, _ in results if outcome.startswith("failed")]
    reused = [p.name for p, outcome, _ in results if outcome == "reused"]
    if reused:
        log(f"lesph study: reused {len(reused)} finished run(s): {', '.join(reused)}")
    if failed:
        log(f"lesph study: {len(failed)} run(s) failed: {', '.join(p.name for p in failed)}")
    done = [root / p.name for p, o, _ in results if not o.startswith("failed")]
    if done:
        path = report.report(done, out, figures=PRESETS[preset]["figures"], times=times,
                             pressure_times=pressure_times, references=references, log=log,
                             tag=f"_{preset}", title=f"lesph study {preset}: "
                             f"{PRESETS[preset]['doc']}", command=command)
        log(f"lesph study: wrote {path}")
    return 1 if failed else 0
