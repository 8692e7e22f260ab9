"""The figures of a report (matplotlib, Agg), from run data and the numbers of
:mod:`lesph.report.metrics`.  Each function writes PNG files into ``out``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .data import label, sorted_runs
from .metrics import N0, n_R


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def spectra_figures(runs, times, spec: dict, out: Path, tag: str, reference=None) -> None:
    """Per Re, an energy- and an enstrophy-spectrum figure: rows = resolutions, columns = times,
    one line per scheme (and the spectral reference at the same tU/L, if given).
    spec: {(run, t): (E, Z, ...)}."""
    plt = _plt()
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
                    for r in sorted_runs([r for r in rr if r.L_dx == L_dx]):
                        if (r, t) in spec:
                            y = spec[(r, t)][q]
                            n = np.arange(y.size)
                            a.loglog(n[1:], y[1:] / (2 * np.pi), lw=1.1, label=label(r.name))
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


def budget_figure(rows, out: Path, tag: str) -> None:
    """Heats Q_X/E_K(0) against tU/L: a panel per run, three panels a row (the three schemes of
    one Re and L/dx side by side).  rows: [(run, budget_numbers)]."""
    if not rows:
        return
    plt = _plt()
    nc = min(3, len(rows))
    nr = -(-len(rows) // nc)
    fig, ax = plt.subplots(nr, nc, figsize=(4.6 * nc, 3.8 * nr), squeeze=False)
    for a in ax.flat[len(rows):]:
        a.set_visible(False)
    for a, (r, _) in zip(ax.flat, rows):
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
    fig.tight_layout()
    fig.savefig(out / f"budget{tag}.png", dpi=110)
    plt.close(fig)


def pressure_figure(L_dx, fields: dict, t: float, out: Path, tag: str) -> None:
    """Schemes by row, Re by column, one colour scale per column.
    fields: {(run name, Re): (p fluctuation grid or None, noise share)}, in report order."""
    plt = _plt()
    schemes = list(dict.fromkeys(k[0] for k in fields))     # run names, in report order
    Res = sorted({k[1] for k in fields})
    fig, ax = plt.subplots(len(schemes), len(Res), figsize=(4.6 * len(Res),
                           4.0 * len(schemes)), squeeze=False)
    for c, Re in enumerate(Res):
        g = {s: fields[(s, Re)] for s in schemes if fields.get((s, Re), (None,))[0] is not None}
        # one scale per column: the median over schemes of the 99.5th percentile of |p'|, so
        # that one very noisy field saturates instead of washing the others out
        vmax = float(np.median([np.nanpercentile(np.abs(v), 99.5) for v, _ in g.values()])) \
            if g else 1.0
        im = None
        for rw, s in enumerate(schemes):
            a = ax[rw, c]
            a.set_xticks([])
            a.set_yticks([])
            if s not in g:
                a.set_title(f"{label(s)}, Re = {Re:.0e}: no snapshot at t = {t:g}", fontsize=8)
                continue
            pf, share = g[s]
            im = a.imshow(pf.T, origin="lower", extent=(0, 1, 0, 1), cmap="RdBu_r",
                          vmin=-vmax, vmax=vmax)
            a.set_title(f"{label(s)}, Re = {Re:.0e}\nnoise share {share:.2g}", fontsize=9)
        if im is not None:
            fig.colorbar(im, ax=ax[:, c].tolist(), shrink=0.7, extend="both",
                         label="(p − ⟨p⟩)/(ρ0 U²)")
    fig.suptitle(f"Pressure at tU/L = {t:g}, L/Δx = {L_dx} (MLS to the {L_dx}² grid)")
    fig.savefig(out / f"pressure_t{t:g}_Ldx{L_dx}{tag}.png", dpi=100)
    plt.close(fig)


def histories_figure(runs, hist: dict, out: Path, tag: str, references=()) -> None:
    """E_K/E_K(0) and Z/Z(0) against tU/L and t - t_tr; a column pair per Re.
    hist: {run: metrics.history(run)}."""
    plt = _plt()
    Res = sorted({r.Re for r in runs})
    fig, ax = plt.subplots(2, 2 * len(Res), figsize=(5 * 2 * len(Res), 7), squeeze=False)
    for c, Re in enumerate(Res):
        for r in sorted_runs([r for r in runs if r.Re == Re]):
            h = hist[r]
            lab = f"{label(r.name)} {r.L_dx}"
            for k, key in enumerate(("E_K", "enstrophy")):
                ax[k, 2 * c].plot(h["t"], h[key], lw=1, label=lab)
                if np.isfinite(h["t_tr"]):
                    ax[k, 2 * c + 1].plot(h["t"] - h["t_tr"], h[key], lw=1, label=lab)
        for ref in references:
            if abs(ref.get("Re", Re) - Re) > 1e-9 * Re:
                continue
            for k, key in enumerate(("E_over_E0", "Z_over_Z0")):
                ax[k, 2 * c].plot(ref["t"], ref[key], "k", lw=0.8, label=ref["name"])
                if np.isfinite(ref["t_tr"]):
                    ax[k, 2 * c + 1].plot(ref["t"] - ref["t_tr"], ref[key], "k", lw=0.8,
                                          label=ref["name"])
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
