"""Transition time of the 8 x 8 Taylor-Green array against the perturbation amplitude (spectral
reference) and the transition of the SPH runs, perturbed only by their packing.

    python validation/spectral/transition_fig.py validation/decaying_turbulence/study/runs/*_Ldx150_seed1

t_tr: first time the energy outside the four Taylor-Green modes exceeds half the total
(lesph.report.transition_time), from the reference's series (every 0.05 L/U) and from the SPH
snapshots (MLS-gridded velocity, every 0.5 L/U, linear in between).  The reference scan is fitted
by t_tr = a + b log10(eps) (eps = perturbation energy / Taylor-Green energy, exponential growth of
the disturbance); each SPH run is then given the amplitude eps* at which the reference would make
the transition at the same time.  Writes transition.png and transition.md next to this file.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np

from lesph import report

HERE = Path(__file__).resolve().parent


def main(argv=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    runs = [report.load_run(d) for d in (sys.argv[1:] if argv is None else argv)]
    scan = [r for r in csv.DictReader(open(HERE / "data" / "transition.csv"))]
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    lines = ["# Transition of the Taylor–Green array: reference amplitude scan and SPH runs", "",
             "Made by `python validation/spectral/transition_fig.py " +
             " ".join(str(r.dir.relative_to(HERE.parent.parent)) if r.dir.is_relative_to(
                 HERE.parent.parent) else str(r.dir) for r in runs) + "`.", "",
             "| reference run | N | ε | t_tr U/L |", "|---|---|---|---|"]
    pts = {}
    for row in scan:
        N, eps, t_tr = int(row["N"]), float(row["eps"]), float(row["t_tr"])
        pts.setdefault(N, []).append((eps, t_tr))
        lines.append(f"| spectral | {N} | {eps:.0e} | {t_tr:.3f} |")
        name = f"ns2d_N{N}_Re{float(row['Re']):.0e}_eps{eps:.0e}_seed{row['seed']}_series.csv"
        ref = report.read_reference(HERE / "data" / name)
        ax[0].semilogy(ref["t"], ref["outside_tg"], "k", lw=0.8 if N == 256 else 1.6,
                       alpha=0.4 + 0.6 * (N > 256))
    a = b = None
    if 256 in pts and len(pts[256]) >= 2:
        e, t = np.array(pts[256]).T
        b, a = np.polyfit(np.log10(e), t, 1)
        ax[1].semilogx(e, t, "ko", label="spectral 256²")
        ee = np.logspace(np.log10(e.min()) - 1, np.log10(e.max()) + 1, 50)
        ax[1].semilogx(ee, a + b * np.log10(ee), "k--", lw=0.8,
                       label=f"t_tr = {a:.2f} {b:+.3f} log10 ε")
        lines += ["", f"Fit over the 256² scan: t_tr U/L = {a:.3f} {b:+.4f} log10 ε "
                  f"(growth rate of the disturbance energy {np.log(10) / -b:.2f} U/L).", ""]
    for N, p in pts.items():
        if N != 256:
            e, t = np.array(p).T
            ax[1].semilogx(e, t, "s", ms=8, mfc="none", label=f"spectral {N}²")
    lines += ["| SPH run | t_tr U/L | equivalent ε* |", "|---|---|---|"]
    for i, r in enumerate(runs):
        ts, fs = report.metrics.outside_tg(r)
        t_tr = report.transition_time(ts, fs)
        c = f"C{i}"
        ax[0].semilogy(ts, np.maximum(fs, 1e-12), "o-", color=c, ms=3, lw=1, label=r.label)
        eps_star = 10 ** ((t_tr - a) / b) if a is not None and np.isfinite(t_tr) else np.nan
        ax[1].axhline(t_tr, color=c, lw=1, label=f"{r.label}: t_tr = {t_tr:.2f}")
        lines.append(f"| {r.label} | {t_tr:.3f} | {eps_star:.1e} |")
    ax[0].axhline(0.5, color="grey", ls=":")
    ax[0].set_xlabel("tU/L")
    ax[0].set_ylabel("energy share outside the 4 TG modes")
    ax[0].set_title("Growth of the disturbance (grey/black: spectral, ε = 1e-10 … 1e-2)")
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("ε (perturbation energy / TG energy)")
    ax[1].set_ylabel("t_tr U/L")
    ax[1].set_title("Transition time")
    ax[1].legend(fontsize=7)
    for x in ax:
        x.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(HERE / "transition.png", dpi=110)
    (HERE / "transition.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
