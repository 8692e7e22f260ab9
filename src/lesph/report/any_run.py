"""The report of a run of any case (``lesph report RUN`` for a case other than
decaying_turbulence): its energies and heat budget, its probes (forces, moments, pressures,
velocities, extents) and its last snapshot's fields, from what the run directory holds.

A run's time series has lesph's own columns up to ``wall_s`` and the case's probes after it
(:meth:`lesph.simulation.Simulation.series_columns`); probes are grouped by the name before
their first ``_`` with trailing digits dropped (``inner_Mz``, ``inner_Fx`` -> ``inner``;
``line3_uy`` -> ``line``), one panel a group.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..budget import HEATS
from ..results import Results, ResultsError
from .data import ReportError


def probe_columns(series: dict) -> list[str]:
    """The case's probe columns: those after ``wall_s``."""
    cols = list(series)
    return cols[cols.index("wall_s") + 1:] if "wall_s" in cols else []


def probe_groups(cols) -> dict[str, list[str]]:
    groups: dict[str, list[str]] = {}
    for c in cols:
        head = c.split("_")[0] if "_" in c else c
        groups.setdefault(re.sub(r"\d+$", "", head) or head, []).append(c)
    return groups


def report_run(d, out: Path, command: str = "") -> list[str]:
    """Figures of the run in ``d`` written into ``out`` (prefixed with the run's name) and the
    markdown lines of its section."""
    d = Path(d)
    try:
        run = Results(d)
        params, series = run.params, run.series
    except ResultsError as e:
        raise ReportError(str(e)) from None
    if len(series.get("t", ())) < 1:
        raise ReportError(f"{d}: the time series is empty")
    name = d.name
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = series["t"]
    md = [f"## `{name}`: {params['case']} with {params['scheme']}", "",
          f"t = {t[-1]:.6g} after {int(series['step'][-1])} steps "
          f"({series['wall_s'][-1]:.0f} s of wall time).", ""]

    # energies and the budget
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    E0 = series["E_K"][0] + series["E_C"][0] + series.get("E_P", np.zeros_like(t))[0]
    for c in ("E_K", "E_C", "E_P"):
        if c in series and np.isfinite(series[c]).any():
            a.plot(t, series[c], label=c)
    a.set_xlabel("t (s)")
    a.set_ylabel("energy (J; J/m in 2D)")
    a.legend()
    heats = [c for c in HEATS if c in series and np.isfinite(series[c]).any()]
    for c in heats:
        b.plot(t, series[c], label=c)
    if "E_residual" in series:
        b.plot(t, series["E_residual"], "k:", label="E_residual")
    b.set_xlabel("t (s)")
    b.set_ylabel("heat −∫P dt (J; J/m in 2D)")
    if heats:
        b.legend(fontsize=8)
    fig.suptitle(f"{name}: energies and heats")
    fig.tight_layout()
    energies = out / f"{name}_energies.png"
    fig.savefig(energies, dpi=110)
    plt.close(fig)
    md += [f"![energies]({energies.name})", ""]
    if "E_residual" in series and abs(E0) > 0:
        r = np.abs(series["E_residual"]).max() / abs(E0)
        md += [f"Energy budget: largest |E_residual| {r:.2e} of E_K + E_C + E_P at t = 0.", ""]

    # probes
    cols = probe_columns(series)
    if cols:
        groups = probe_groups(cols)
        n = len(groups)
        fig, axes = plt.subplots(1, n, figsize=(4.5 * n, 3.8), squeeze=False)
        for ax, (g, members) in zip(axes[0], groups.items()):
            for c in members:
                ax.plot(t, series[c], label=c)
            ax.set_xlabel("t (s)")
            ax.set_title(g)
            if len(members) <= 12:
                ax.legend(fontsize=7)
        fig.tight_layout()
        probes = out / f"{name}_probes.png"
        fig.savefig(probes, dpi=110)
        plt.close(fig)
        md += [f"![probes]({probes.name})", "", "| probe | at the end | min | max |",
               "|---|---|---|---|"]
        md += [f"| {c} | {series[c][-1]:.6g} | {np.nanmin(series[c]):.6g} | "
               f"{np.nanmax(series[c]):.6g} |" for c in cols]
        md += [""]

    # the last snapshot's fields
    if run.times:
        ts, pts, f = run.snapshot()
        fields = out / f"{name}_fields.png"
        if _fields_figure(plt, pts, f, ts, fields, name):
            md += [f"![fields at t = {ts:g}]({fields.name})", ""]
    return md


def _fields_figure(plt, pts, f, t, path, name) -> bool:
    """|u| and, where the snapshot has it, p of the fluid (walls grey); a 3D run's slab
    |z - z_mid| < dx/2.  False when there is nothing to draw."""
    kind = f.get("kind", np.zeros(pts.shape[1]))
    x = pts
    keep = np.ones(x.shape[1], dtype=bool)
    dim = 3 if np.ptp(x[2]) > 0 else 2
    if dim == 3:
        dx = np.median(np.diff(np.unique(np.round(x[2], 12)))) if x.shape[1] > 1 else 1.0
        zm = 0.5 * (x[2].min() + x[2].max())
        keep = np.abs(x[2] - zm) < 0.5 * dx + 1e-12
    if not keep.any() or "velocity" not in f:
        return False
    shown = [("|u| (m/s)", np.linalg.norm(f["velocity"][:dim], axis=0))]
    if "p" in f:
        shown.append(("p (Pa)", f["p"]))
    fig, axes = plt.subplots(1, len(shown), figsize=(5.5 * len(shown), 4.6), squeeze=False)
    fl, wl = keep & (kind == 0), keep & (kind != 0)
    s = max(0.2, 2e4 / max(1, keep.sum()))       # marker area (pt^2): the particles touch
    for ax, (label, v) in zip(axes[0], shown):
        ax.scatter(x[0, wl], x[1, wl], s=s, c="0.6", linewidths=0)
        sc = ax.scatter(x[0, fl], x[1, fl], s=s, c=v[fl], cmap="viridis", linewidths=0)
        fig.colorbar(sc, ax=ax, label=label)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    fig.suptitle(f"{name} at t = {t:g}" + (" (the slab at mid z)" if dim == 3 else ""))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True
