"""Figures and tables of finished decaying-turbulence runs (``lesph report``, ``lesph study``);
runs of any other case get :mod:`lesph.report.any_run`'s report.

Everything is computed from what a run directory holds (params.toml, timeseries.csv and the
snapshots), so figures can be redrawn without recomputing.  One module a concern:
:mod:`~lesph.report.data` (run directories, references, MLS gridding),
:mod:`~lesph.report.metrics` (the numbers), :mod:`~lesph.report.tables` (markdown) and
:mod:`~lesph.report.figures` (PNG).  The report has four parts:

* **spectra** (seed Figs. 1, 2): u, v (not u + du) MLS-interpolated to the N_g = L/dx periodic
  grid (:mod:`lesph.mls`, docs/physics.md §9.2), E(n) and Z(n) shell sums (:mod:`lesph.spectra`,
  §9.3), E(k)/(U^2 L) against kL/(2 pi) with the k^-5/3 (n < n_0) and k^-3 (n > n_0) guide
  lines, n_0 = 4 sqrt 2, and a marker at k_R = 2 pi/R.  Table: least-squares slopes of log E on
  log n in the inverse range 2 <= n <= 5 and the direct range 6 <= n <= n_R/2 (n_R = L/R), the
  slope of Z in the direct range, the energy share of the band k_R/2 < k < k_R, the Parseval
  residual, and the number of MLS holes (nodes with no particle within R, filled from their
  neighbours for the FFT: a void in the particles, which the images show).
* **budget** (Fig. 3): Q_nu, Q_T, Q_delta (and Q_PST, the closure residual) / E_K(0) against
  tU/L from the time series (lesph.budget), and Q_nu/(Q_T + Q_delta) at the last time.
* **pressure** (Fig. 4): (p - <p>)/(rho0 U^2) gridded by the same MLS, schemes by row, Re by
  column, one colour scale per column; the share of the pressure variance above k_R/2.
* **histories**: E_K/E_K(0), Z/Z(0) against tU/L and against t - t_tr, with an optional
  spectral reference; t_tr is when the energy outside the four Taylor-Green modes (+-4, +-4)
  first exceeds half the total, from the gridded snapshot velocities (linear in t between
  snapshots).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from .. import io
from . import figures, metrics, tables
from .data import ReportError, Run, load_run, read_reference, read_series, sorted_runs
from .metrics import transition_time

FIGURES = ("spectra", "budget", "pressure", "histories")

# the seed's times (Headway Figs. 1-4): the defaults where every run has a snapshot there
TIMES = (1.0, 2.0, 3.0, 5.0)
PRESSURE_TIME = 3.0


def _has(t: float, ts) -> bool:
    return any(abs(s - t) < 1e-9 * max(1.0, abs(t)) for s in ts)


def choose_times(runs, times=None, pressure_times=None, log=None):
    """The spectra times and the pressure times of a report.  Given ones are kept, and each run
    that has no snapshot at some of them is named in one line to ``log``; left out (None),
    they are the seed's times (:data:`TIMES`, :data:`PRESSURE_TIME`) that every run has a
    snapshot at, or, for runs that end earlier, up to four of their common snapshot times
    (the last included) and the latest of them before PRESSURE_TIME."""
    common = sorted(set.intersection(*[{round(t, 9) for t in r.times() if t > 0}
                                       for r in runs]))
    if times is None:
        times = [t for t in TIMES if _has(t, common)]
        if not times and common:
            pick = np.unique(np.linspace(0, len(common) - 1, min(4, len(common))).round())
            times = [common[int(k)] for k in pick]
    if pressure_times is None:
        below = [t for t in common if t <= PRESSURE_TIME * (1 + 1e-9)]
        pressure_times = [PRESSURE_TIME if _has(PRESSURE_TIME, common) else (
            below[-1] if below else (common[-1] if common else PRESSURE_TIME))]
    if log is not None:
        for r in runs:
            miss = [t for t in (*times, *pressure_times) if not _has(t, r.times())]
            if miss:
                last = r.series["t"][-1]
                log(f"lesph: report: {r.dir.name} has no snapshot at t = "
                    f"{', '.join(f'{t:g}' for t in dict.fromkeys(miss))} (it ends at t = "
                    f"{last:g}); its curves and panels there are left out")
    return list(times), list(pressure_times)

__all__ = ["FIGURES", "ReportError", "Run", "load_run", "read_reference", "read_series",
           "report", "transition_time"]


def _spectra(runs, times, out, tag, reference) -> list[str]:
    spec = {}
    for r in sorted_runs(runs):
        for t in times:
            s = metrics.spectra(r, t)
            if s is not None:
                spec[(r, t)] = s
    figures.spectra_figures(runs, times, spec, out, tag, reference)
    return tables.spectra_table(spec)


def _budget(runs, out, tag) -> list[str]:
    rows = [(r, metrics.budget_numbers(r)) for r in sorted_runs(runs) if metrics.has_budget(r)]
    figures.budget_figure(rows, out, tag)
    return tables.budget_table(rows)


def _pressure(runs, ts, out, tag) -> list[str]:
    rows = []
    for t in ts:
        for L_dx in sorted({r.L_dx for r in runs}):
            fields = {}                 # in the report order of sorted_runs
            for r in sorted_runs(runs):
                if r.L_dx == L_dx:
                    pf = metrics.pressure_fluctuation(r, t)
                    share = metrics.pressure_noise(pf, L_dx) if pf is not None else np.nan
                    fields[(r.name, r.Re)] = (pf, share)
            figures.pressure_figure(L_dx, fields, t, out, tag)
            for (s, Re), (pf, share) in fields.items():
                if pf is not None:
                    rows.append((s, Re, L_dx, t, float(np.nanstd(pf)), share))
    return tables.pressure_table(rows)


def _histories(runs, out, tag, refs, times) -> list[str]:
    hist = {r: metrics.history(r) for r in runs}
    figures.histories_figure(runs, hist, out, tag, refs)
    rows = []
    for Re in sorted({r.Re for r in runs}):
        for r in sorted_runs([r for r in runs if r.Re == Re]):
            h, q = hist[r], r.series
            rows.append((r.label, int(q["step"][-1]), float(q["wall_s"][-1]), h["t_tr"],
                         metrics.at_times(h["t"], h["E_K"], times),
                         metrics.at_times(h["t"], h["enstrophy"], times)))
        for ref in refs:
            if abs(ref.get("Re", Re) - Re) <= 1e-9 * Re:
                rows.append((ref["name"], None, None, ref["t_tr"],
                             [float(np.interp(s, ref["t"], ref["E_over_E0"])) for s in times],
                             [float(np.interp(s, ref["t"], ref["Z_over_Z0"])) for s in times]))
    return tables.histories_table(rows, times)


def report(run_dirs, out, figures=FIGURES, times=None, pressure_times=None,
           references=(), tag="", title="Decaying-turbulence report", command="",
           log=None) -> Path:
    """Write the figures and ``summary<tag>.md`` for the runs in ``run_dirs`` into ``out``;
    ``times`` and ``pressure_times`` as :func:`choose_times` settles them, ``log`` gets one line
    per run that misses some of them."""
    unknown = set(figures) - set(FIGURES)
    if unknown:
        raise ReportError(f"unknown figure(s) {sorted(unknown)}; known: {', '.join(FIGURES)}")
    if not run_dirs:
        raise ReportError("no run directories given")
    cases = {case_of(d) for d in run_dirs}
    if cases != {"decaying_turbulence"}:
        if "decaying_turbulence" in cases:
            raise ReportError("decaying_turbulence runs are reported together, apart from "
                              "runs of other cases")
        return _report_any(run_dirs, Path(out), tag, command)
    runs = [load_run(d) for d in run_dirs]
    times, pressure_times = choose_times(runs, times, pressure_times, log)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    # matplotlib's own warnings (a font, an empty legend) are not the user's business
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="matplotlib")
        return _write(runs, out, figures, times, pressure_times, references, tag, title,
                      command)


def case_of(d) -> str | None:
    """The case of the run directory ``d`` (its params.toml), None without one."""
    from ..config import load_toml
    p = Path(d) / "params.toml"
    if not p.is_file():
        raise ReportError(f"{d}: no params.toml (not a lesph run directory, or not started)")
    return load_toml(p).get("case")


def _report_any(run_dirs, out: Path, tag: str, command: str) -> Path:
    """The report of runs of any other case (:mod:`lesph.report.any_run`): a section each."""
    from .any_run import report_run
    out.mkdir(parents=True, exist_ok=True)
    md = ["# Run report", ""] + ([f"Made by `{command}`.", ""] if command else [])
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="matplotlib")
        for d in run_dirs:
            md += report_run(d, out, command)
    path = out / f"summary{tag}.md"
    io.atomic_write_text(path, "\n".join(md) + "\n")
    return path


def _write(runs, out, figures, times, pressure_times, references, tag, title, command) -> Path:
    refs = [read_reference(p) if not isinstance(p, dict) else p for p in references]
    md = [f"# {title}", ""]
    if command:
        md += [f"Made by `{command}`.", ""]
    md += ["Runs: " + ", ".join(f"`{r.dir.name}` (t = {r.series['t'][-1]:g})" for r in runs), ""]
    if "spectra" in figures:
        md += ["## Energy spectra", "",
               *_spectra(runs, list(times), out, tag, refs[0] if refs else None), ""]
    if "budget" in figures:
        md += ["## Heat budget", "", *_budget(runs, out, tag), ""]
    if "pressure" in figures:
        md += ["## Pressure", "", *_pressure(runs, pressure_times, out, tag), ""]
    if "histories" in figures:
        md += ["## Energy and enstrophy", "", *_histories(runs, out, tag, refs, times), ""]
    path = out / f"summary{tag}.md"
    io.atomic_write_text(path, "\n".join(md) + "\n")
    return path
