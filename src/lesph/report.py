"""Figures and tables of finished decaying-turbulence runs (``lesph report``, ``lesph study``).

Everything is computed from what a run directory holds (params.toml, timeseries.csv and the
snapshots), so figures can be redrawn without recomputing:

* **spectra** (seed Figs. 1, 2): u, v (not u + du) MLS-interpolated to the N_g = L/dx periodic
  grid (:mod:`lesph.mls`, spec §9.2), E(n) and Z(n) shell sums (:mod:`lesph.spectra`, §9.3),
  E(k)/(U^2 L) against kL/(2 pi) with the k^-5/3 (n < n_0) and k^-3 (n > n_0) guide lines,
  n_0 = 4 sqrt 2, and a marker at k_R = 2 pi/R.  Table: least-squares slopes of log E on log n
  in the inverse range 2 <= n <= 5 and the direct range 6 <= n <= n_R/2 (n_R = L/R), the slope of
  Z in the direct range, the energy share of the band k_R/2 < k < k_R, the Parseval residual,
  and the number of MLS holes (nodes with no particle within R, filled from their neighbours
  for the FFT: a void in the particles, which the images show).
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

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import io
from .config import load_toml
from .domain import Box
from .kernels import SUPPORT_Q
from .mls import fill_holes, mls_to_grid
from .spectra import (energy_share_in_modes, energy_spectrum, enstrophy_spectrum,
                      parseval_residual, taylor_green_modes, variance_share_above)

LABEL = {"ql_delta_les": "QL-δ-LES-SPH", "delta_les": "δ-LES-SPH", "sps": "SPS (D&R 2006)",
         "delta_sph": "δ-SPH"}
SCHEME_ORDER = ["sps", "delta_les", "ql_delta_les", "delta_sph"]
N0 = 4 * np.sqrt(2.0)          # |n| of the Taylor-Green modes, the seed's k_0 L/(2 pi) = 5.66
FIGURES = ("spectra", "budget", "pressure", "histories")


class ReportError(RuntimeError):
    """A run directory cannot be reported on (missing files, wrong case)."""


def n_R(L_dx: int) -> float:
    """Integer wavenumber of k_R = 2 pi/R: L/R with R = 2h = 4 dx  [spec §0.3]."""
    return L_dx / (2.0 * SUPPORT_Q)


@dataclass
class Run:
    """A finished (or partial) decaying-turbulence run directory; ``params`` are the resolved
    parameters of its params.toml (every key present)."""

    dir: Path
    params: dict
    series: dict = field(repr=False)
    snapshots: list = field(repr=False)         # (t, relative path) of the .pvd index

    def __post_init__(self):
        case = self.params[self.params["case"]]
        self.scheme = self.params["scheme"]
        self.Re, self.L_dx, self.seed = float(case["Re"]), int(case["L_dx"]), int(case["seed"])
        self.L, self.U, self.rho0 = float(case["L"]), float(case["U"]), float(case["rho0"])
        self.R = self.L / n_R(self.L_dx)
        self.label = f"{LABEL.get(self.scheme, self.scheme)}, Re {self.Re:.0e}, L/Δx {self.L_dx}"
        self._grid_cache = {}

    def velocity_grid(self, t: float):
        """(gridded velocity at t with MLS holes filled, number of holes), or (None, 0): the
        spectra need a complete grid (:func:`lesph.mls.fill_holes`)."""
        ug = self.grid(t, "velocity")
        return (None, 0) if ug is None else fill_holes(ug)

    def times(self) -> list[float]:
        return [t for t, _ in self.snapshots]

    def snapshot(self, t: float):
        for time, rel in self.snapshots:
            if abs(time - t) < 1e-9 * max(1.0, abs(t)):
                return io.read_vtp(self.dir / rel)
        return None

    def grid(self, t: float, name: str):
        """Field ``name`` of the snapshot at t on the L_dx^2 periodic grid (MLS, radius R);
        vectors as (2, N_g, N_g).  None when there is no snapshot at t."""
        key = (round(t, 9), name)
        if key not in self._grid_cache:
            snap = self.snapshot(t)
            if snap is None:
                return None
            x, f = snap
            v = f[name][:2] if f[name].ndim == 2 else f[name]
            box = Box((0.0, 0.0), (self.L, self.L), (True, True))
            self._grid_cache[key] = mls_to_grid(x[:2], f["V"], v, box, self.L_dx, self.R)
        return self._grid_cache[key]


def read_columns(path) -> dict[str, np.ndarray]:
    """Columns of a CSV written by lesph or the validation scripts (:func:`lesph.io.read_csv`):
    float arrays, and string arrays for non-numeric columns (dt_limit)."""
    try:
        cols, rows = io.read_csv(path)
    except (OSError, ValueError) as e:
        raise ReportError(str(e)) from None
    if not rows:
        raise ReportError(f"{path} has no rows")
    out = {}
    for k, c in enumerate(cols):
        v = [r[k] for r in rows]
        out[c] = np.array(v, dtype=float if all(isinstance(x, float) for x in v) else str)
    return out


def read_series(path: Path) -> dict[str, np.ndarray]:
    """A run's timeseries.csv as columns; dt_limit (binding limit names) stays strings."""
    out = read_columns(path)
    if "dt_limit" in out:
        out["dt_limit"] = out["dt_limit"].astype(str)
    return out


def load_run(d) -> Run:
    d = Path(d)
    for f in ("params.toml", "timeseries.csv", "particles.pvd"):
        if not (d / f).is_file():
            raise ReportError(f"{d}: no {f} (not a lesph run directory, or not started)")
    params = load_toml(d / "params.toml")
    if params.get("case") != "decaying_turbulence":
        raise ReportError(f"{d}: case {params.get('case')!r}; reports are for "
                          f"decaying_turbulence runs")
    return Run(d, params, read_series(d / "timeseries.csv"),
               list(io.PVDIndex(d / "particles.pvd").entries))


def _sorted(runs):
    return sorted(runs, key=lambda r: (r.Re, r.L_dx, SCHEME_ORDER.index(r.scheme)
                                       if r.scheme in SCHEME_ORDER else 9, r.seed))


# ---------------------------------------------------------------------------------- numbers
def slope(n, E, lo, hi) -> float:
    """Least-squares slope of log E on log n over lo <= n <= hi (E > 0); NaN if < 3 points."""
    n, E = np.asarray(n, float), np.asarray(E, float)
    m = (n >= lo) & (n <= hi) & (E > 0)
    if m.sum() < 3:
        return float("nan")
    return float(np.polyfit(np.log(n[m]), np.log(E[m]), 1)[0])


def spectrum_numbers(E, Z, L_dx) -> dict:
    n = np.arange(E.size)
    n_R_ = n_R(L_dx)
    band = (n > n_R_ / 2) & (n < n_R_)
    return {"slope_inverse": slope(n, E, 2, 5), "slope_direct": slope(n, E, 6, n_R_ / 2),
            "slope_Z_direct": slope(n, Z, 6, n_R_ / 2),
            "band_share": float(E[band].sum() / E[1:].sum())}


def transition_time(t, outside, level=0.5) -> float:
    """First time at which ``outside`` (share of the energy outside the Taylor-Green modes)
    reaches ``level``, linear between samples; NaN if never."""
    t, f = np.asarray(t, float), np.asarray(outside, float)
    above = np.flatnonzero(f >= level)
    if above.size == 0:
        return float("nan")
    k = above[0]
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - f[k - 1]) * (t[k] - t[k - 1]) / (f[k] - f[k - 1]))


def outside_tg(run: Run) -> tuple[np.ndarray, np.ndarray]:
    """(t, share of the gridded kinetic energy outside the four Taylor-Green modes)."""
    modes = taylor_green_modes(4)
    ts, fs = [], []
    for t in run.times():
        ug, _ = run.velocity_grid(t)
        if ug is None:
            continue
        ts.append(t)
        fs.append(1.0 - energy_share_in_modes(ug, modes))
    return np.array(ts), np.array(fs)


def read_reference(path) -> dict:
    """A spectral-reference series (validation/spectral/run.py *_series.csv), with its spectra
    file beside it if present."""
    path = Path(path)
    ref = read_columns(path)
    ref["name"] = path.name.replace("_series.csv", "")
    for part in ref["name"].split("_"):
        if part.startswith("Re"):
            ref["Re"] = float(part[2:])
    sp = path.with_name(path.name.replace("_series.csv", "_spectra.csv"))
    if sp.exists():
        ref["spectra"] = read_columns(sp)
    ref["t_tr"] = transition_time(ref["t"], ref["outside_tg"])
    return ref


# ---------------------------------------------------------------------------------- figures
def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def spectra_figure(runs, times, out: Path, tag: str, reference=None) -> list[str]:
    """Per Re, an energy- and an enstrophy-spectrum figure: rows = resolutions, columns = times,
    one line per scheme (and the spectral reference at the same tU/L, if given)."""
    plt = _plt()
    lines = ["| scheme | Re | L/Δx | tU/L | slope E, 2 ≤ n ≤ 5 | slope E, 6 ≤ n ≤ n_R/2 | "
             "slope Z, 6 ≤ n ≤ n_R/2 | E share k_R/2…k_R | Parseval residual | MLS holes |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    spec = {}
    for r in _sorted(runs):
        for t in times:
            ug, holes = r.velocity_grid(t)
            if ug is None:
                continue
            E = energy_spectrum(ug) / r.U ** 2
            Z = enstrophy_spectrum(ug, r.L) * (r.L / r.U) ** 2
            spec[(r.dir, t)] = (E, Z)
            num = spectrum_numbers(E, Z, r.L_dx)
            lines.append(
                f"| {r.scheme} | {r.Re:.0e} | {r.L_dx} | {t:g} | {num['slope_inverse']:.2f} "
                f"| {num['slope_direct']:.2f} | {num['slope_Z_direct']:.2f} | "
                f"{num['band_share']:.2e} | {parseval_residual(ug):.1e} | {holes} |")
    for q, (qname, ylab, guides) in enumerate((
            ("spectra", "E(k)/(U²L)", ((-5 / 3, "orange"), (-3.0, "green"))),
            ("enstrophy_spectra", "Z(k) L/U²", ((1 / 3, "orange"), (-1.0, "green"))))):
        for Re in sorted({r.Re for r in runs}):
            rr = [r for r in runs if r.Re == Re]
            res = sorted({r.L_dx for r in rr})
            fig, ax = plt.subplots(len(res), len(times), figsize=(4 * len(times),
                                   3.4 * len(res)), sharex=True, sharey=True, squeeze=False)
            for i, L_dx in enumerate(res):
                nR = n_R(L_dx)
                for j, t in enumerate(times):
                    a = ax[i, j]
                    for r in _sorted([r for r in rr if r.L_dx == L_dx]):
                        if (r.dir, t) in spec:
                            y = spec[(r.dir, t)][q]
                            n = np.arange(y.size)
                            a.loglog(n[1:], y[1:] / (2 * np.pi), lw=1.1,
                                     label=LABEL.get(r.scheme))
                    key = f"{'EZ'[q]}_t{t:g}"
                    if reference is not None and abs(reference.get("Re", Re) - Re) <= 1e-9 * Re \
                            and key in reference.get("spectra", {}):
                        sp = reference["spectra"]
                        a.loglog(sp["n"][1:], sp[key][1:] / (2 * np.pi), "k", lw=0.8,
                                 label="spectral " + reference["name"].split("_")[1])
                    # guide lines anchored at n_0 (inverse range left, direct range right)
                    ni, nd = np.linspace(1, N0, 10), np.linspace(N0, nR, 10)
                    lvl = 1e-2 if q == 0 else 1.0
                    a.loglog(ni, lvl * (ni / N0) ** guides[0][0], "--", color=guides[0][1], lw=1)
                    a.loglog(nd, lvl * (nd / N0) ** guides[1][0], "--", color=guides[1][1], lw=1)
                    a.axvline(nR, color="k", lw=0.8, ls=":")
                    a.set_xlim(0.8, 0.6 * max(res))      # the SPH grids' Nyquist range
                    a.set_title(f"L/Δx = {L_dx}, tU/L = {t:g}", fontsize=9)
                    if q == 0:
                        a.set_ylim(1e-9, 1)
                    else:
                        a.set_ylim(1e-4, 1e4)
                    a.grid(alpha=0.3, which="both")
                    if i == len(res) - 1:
                        a.set_xlabel("kL/(2π)")
                    if j == 0:
                        a.set_ylabel(ylab)
            ax[0, 0].legend(fontsize=7)
            what = "Energy" if q == 0 else "Enstrophy"
            g = "k^-5/3, k^-3" if q == 0 else "k^1/3, k^-1"
            fig.suptitle(f"{what} spectra, Re = {Re:.0e} (dashed: {g} about n_0 = 4√2; "
                         f"dotted: k_R = 2π/R)")
            fig.tight_layout()
            fig.savefig(out / f"{qname}_Re{Re:.0e}{tag}.png", dpi=110)
            plt.close(fig)
    return lines


def budget_figure(runs, out: Path, tag: str) -> list[str]:
    """Heats Q_X/E_K(0) against tU/L: a panel per (Re, L/dx, scheme) with the budget on."""
    plt = _plt()
    rr = [r for r in _sorted(runs) if "Q_nu" in r.series and np.isfinite(r.series["Q_nu"]).all()]
    lines = ["| scheme | Re | L/Δx | tU/L | Q_ν/E_K(0) | Q_T/E_K(0) | Q_δ/E_K(0) | Q_PST/E_K(0) | "
             "Q_ν/(Q_T+Q_δ) | E_K/E_K(0) | closure residual / dissipated |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    if not rr:
        return lines
    # three panels a row (the three schemes of one Re and L/dx side by side), not one long row
    nc = min(3, len(rr))
    nr = -(-len(rr) // nc)
    fig, ax = plt.subplots(nr, nc, figsize=(4.6 * nc, 3.8 * nr), squeeze=False)
    for a in ax.flat[len(rr):]:
        a.set_visible(False)
    for a, r in zip(ax.flat, rr):
        q = r.series
        E0 = q["E_K"][0]
        t = q["t"] * r.U / r.L
        for key, lab, c in (("Q_nu", "Q_ν", "C0"), ("Q_T", "Q_T", "C1"),
                            ("Q_delta", "Q_δ", "C2"), ("Q_PST", "Q_PST", "C3")):
            if np.abs(q[key]).max() > 0:
                a.plot(t, q[key] / E0, color=c, label=lab)
        a.plot(t, q["E_K"] / E0, "k--", lw=0.8, label="E_K")
        a.plot(t, q["E_residual"] / E0, "k:", lw=0.8, label="closure residual")
        a.set_title(r.label, fontsize=9)
        a.set_xlabel("tU/L")
        a.set_ylabel("/ E_K(0)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
        dis = q["Q_nu"][-1] + q["Q_T"][-1] + q["Q_delta"][-1]
        lesq = q["Q_T"][-1] + q["Q_delta"][-1]
        ratio = q["Q_nu"][-1] / lesq if lesq > 0 else float("inf")
        worst = float(np.max(np.abs(q["E_residual"][1:]) /
                             np.maximum(q["Q_nu"] + q["Q_T"] + q["Q_delta"], 1e-300)[1:]))
        lines.append(f"| {r.scheme} | {r.Re:.0e} | {r.L_dx} | {t[-1]:.3g} | "
                     f"{q['Q_nu'][-1] / E0:.4f} | {q['Q_T'][-1] / E0:.4f} | "
                     f"{q['Q_delta'][-1] / E0:.4f} | {q['Q_PST'][-1] / E0:.2e} | {ratio:.3g} | "
                     f"{q['E_K'][-1] / E0:.4f} | {q['E_residual'][-1] / dis:.2e} "
                     f"(max {worst:.2e}) |")
    fig.tight_layout()
    fig.savefig(out / f"budget{tag}.png", dpi=110)
    plt.close(fig)
    return lines


def pressure_figure(runs, t: float, out: Path, tag: str) -> list[str]:
    """Schemes by row, Re by column, one colour scale per column (per resolution: a figure)."""
    plt = _plt()
    lines = ["| scheme | Re | L/Δx | tU/L | p' rms/(ρ0U²) | variance share above k_R/2 |",
             "|---|---|---|---|---|---|"]
    for L_dx in sorted({r.L_dx for r in runs}):
        rr = [r for r in runs if r.L_dx == L_dx]
        schemes = [s for s in SCHEME_ORDER if any(r.scheme == s for r in rr)]
        Res = sorted({r.Re for r in rr})
        fig, ax = plt.subplots(len(schemes), len(Res), figsize=(4.6 * len(Res),
                               4.0 * len(schemes)), squeeze=False)
        for c, Re in enumerate(Res):
            g = {}
            for r in rr:
                if r.Re == Re:
                    pg = r.grid(t, "p")
                    if pg is not None:
                        g[r.scheme] = (pg - np.nanmean(pg)) / (r.rho0 * r.U ** 2)
            # one scale per column: the median over schemes of the 99.5th percentile of |p'|,
            # so that one very noisy field saturates instead of washing the others out
            vmax = float(np.median([np.nanpercentile(np.abs(v), 99.5) for v in g.values()])) \
                if g else 1.0
            im = None
            for rw, s in enumerate(schemes):
                a = ax[rw, c]
                a.set_xticks([])
                a.set_yticks([])
                if s not in g:
                    a.set_title(f"{LABEL.get(s, s)}, Re = {Re:.0e}: no snapshot at t = {t:g}",
                                fontsize=8)
                    continue
                share = variance_share_above(np.nan_to_num(g[s]), n_R(L_dx) / 2)
                im = a.imshow(g[s].T, origin="lower", extent=(0, 1, 0, 1), cmap="RdBu_r",
                              vmin=-vmax, vmax=vmax)
                a.set_title(f"{LABEL.get(s, s)}, Re = {Re:.0e}\nnoise share {share:.2g}",
                            fontsize=9)
                lines.append(f"| {s} | {Re:.0e} | {L_dx} | {t:g} | {np.nanstd(g[s]):.4f} | "
                             f"{share:.4f} |")
            if im is not None:
                fig.colorbar(im, ax=ax[:, c].tolist(), shrink=0.7, extend="both",
                             label="(p − ⟨p⟩)/(ρ0 U²)")
        fig.suptitle(f"Pressure at tU/L = {t:g}, L/Δx = {L_dx} (MLS to the {L_dx}² grid)")
        fig.savefig(out / f"pressure_t{t:g}_Ldx{L_dx}{tag}.png", dpi=100)
        plt.close(fig)
    return lines


def histories_figure(runs, out: Path, tag: str, references=(), times=(1.0, 2.0, 3.0, 5.0)
                     ) -> list[str]:
    """E_K/E_K(0) and Z/Z(0) against tU/L and t - t_tr; a column per Re."""
    plt = _plt()
    Res = sorted({r.Re for r in runs})
    fig, ax = plt.subplots(2, 2 * len(Res), figsize=(5 * 2 * len(Res), 7), squeeze=False)
    ts_ = ", ".join(f"{t:g}" for t in times)
    lines = [f"| run | steps | wall (s) | t_tr U/L (energy outside the TG modes > 1/2) | "
             f"E_K/E_K(0) at t = {ts_} | Z/Z(0) at t = {ts_} |", "|---|---|---|---|---|---|"]
    for c, Re in enumerate(Res):
        for r in _sorted([r for r in runs if r.Re == Re]):
            q = r.series
            t = q["t"] * r.U / r.L
            ts, fs = outside_tg(r)
            t_tr = transition_time(ts * r.U / r.L, fs)
            lab = f"{LABEL.get(r.scheme)} {r.L_dx}"
            for k, key in enumerate(("E_K", "enstrophy")):
                y = q[key] / q[key][0]
                ax[k, 2 * c].plot(t, y, lw=1, label=lab)
                if np.isfinite(t_tr):
                    ax[k, 2 * c + 1].plot(t - t_tr, y, lw=1, label=lab)

            def at(key):
                return ", ".join(f"{np.interp(s, t, q[key]) / q[key][0]:.4f}"
                                 if s <= t[-1] * (1 + 1e-9) else "–" for s in times)
            lines.append(f"| {r.label} | {int(q['step'][-1])} | {q['wall_s'][-1]:.0f} | "
                         f"{t_tr:.3f} | {at('E_K')} | {at('enstrophy')} |")
        for ref in references:
            if abs(ref.get("Re", Re) - Re) > 1e-9 * Re:
                continue
            for k, key in enumerate(("E_over_E0", "Z_over_Z0")):
                ax[k, 2 * c].plot(ref["t"], ref[key], "k", lw=0.8, label=ref["name"])
                if np.isfinite(ref["t_tr"]):
                    ax[k, 2 * c + 1].plot(ref["t"] - ref["t_tr"], ref[key], "k", lw=0.8,
                                          label=ref["name"])
            y = {k: ref[k] for k in ("E_over_E0", "Z_over_Z0")}
            lines.append(f"| {ref['name']} | – | – | {ref['t_tr']:.3f} | " + ", ".join(
                f"{np.interp(s, ref['t'], y['E_over_E0']):.4f}" for s in times) +
                " | " + ", ".join(f"{np.interp(s, ref['t'], y['Z_over_Z0']):.4f}"
                                  for s in times) + " |")
        for k, name in enumerate(("E_K/E_K(0)", "Z/Z(0)")):
            ax[k, 2 * c].set_ylabel(name)
            ax[k, 2 * c].set_xlabel("tU/L")
            ax[k, 2 * c + 1].set_xlabel("(t − t_tr)U/L")
            for a in ax[k, 2 * c: 2 * c + 2]:
                a.grid(alpha=0.3)
        ax[0, 2 * c].set_title(f"Re = {Re:.0e}")
        ax[0, 2 * c + 1].set_title(f"Re = {Re:.0e}, transition-aligned")
        ax[0, 2 * c].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"histories{tag}.png", dpi=110)
    plt.close(fig)
    return lines


def report(run_dirs, out, figures=FIGURES, times=(1.0, 2.0, 3.0, 5.0), pressure_time=3.0,
           references=(), tag="", title="Decaying-turbulence report", command="") -> Path:
    """Write the figures and ``summary<tag>.md`` for the runs in ``run_dirs`` into ``out``."""
    unknown = set(figures) - set(FIGURES)
    if unknown:
        raise ReportError(f"unknown figure(s) {sorted(unknown)}; known: {', '.join(FIGURES)}")
    runs = [load_run(d) for d in run_dirs]
    if not runs:
        raise ReportError("no run directories given")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    refs = [read_reference(p) if not isinstance(p, dict) else p for p in references]
    md = [f"# {title}", ""]
    if command:
        md += [f"Made by `{command}`.", ""]
    md += ["Runs: " + ", ".join(f"`{r.dir.name}` (t = {r.series['t'][-1]:g})" for r in runs), ""]
    if "spectra" in figures:
        md += ["## Energy spectra", "", *spectra_figure(runs, list(times), out, tag,
                                                        refs[0] if refs else None), ""]
    if "budget" in figures:
        md += ["## Heat budget", "", *budget_figure(runs, out, tag), ""]
    if "pressure" in figures:
        md += ["## Pressure", "", *pressure_figure(runs, pressure_time, out, tag), ""]
    if "histories" in figures:
        md += ["## Energy and enstrophy", "", *histories_figure(runs, out, tag, refs, times), ""]
    path = out / f"summary{tag}.md"
    io.atomic_write_text(path, "\n".join(md) + "\n")
    return path
