"""Energy spectra of the decaying-turbulence runs (a first look ahead of issue 4's full study).

    python validation/decaying_turbulence/spectra_fig.py            # L/dx = 150
    python validation/decaying_turbulence/spectra_fig.py --L-dx 300

For each run made by run.py and each snapshot time tU/L = 1, 2, 3, 5: u and v (not u + du) are
MLS-interpolated onto the N_g = L/dx periodic grid (lesph.mls, spec §9.2), E(n) is the shell sum
of 1/2(|u^|^2 + |v^|^2) (lesph.spectra, spec §9.3) and E(k) = E(n) L/(2 pi) is plotted against
kL/(2 pi) with the k^-5/3 (n < n_0) and k^-3 (n > n_0) guide lines, n_0 = 5.66, and a marker at
k_R = 2 pi/R.  Writes spectra_Ldx<N>.png and spectra_Ldx<N>.md next to this file: per run and
time the least-squares slope of log E against log n over 6 <= n <= L/(8 dx) (the direct range,
up to k_R/2), the share of the energy in k_R/2 < k < k_R, and the Parseval residual of the grid.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from lesph.spectra import energy_spectrum, parseval_residual

from plot import HERE, LABEL, RES, SCHEMES, grid_field, run_dir

TIMES = [1.0, 2.0, 3.0, 5.0]
N0 = 5.66


def spectrum(d: Path, t: float, L_dx: int):
    ug = grid_field(d, t, L_dx, "velocity")
    return None if ug is None else (energy_spectrum(ug), parseval_residual(ug))


def main(argv=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--L-dx", type=int, default=150)
    a = ap.parse_args(argv)
    L_dx = a.L_dx
    n_R = L_dx / 4.0
    fig, ax = plt.subplots(len(RES), len(TIMES), figsize=(4 * len(TIMES), 3.6 * len(RES)),
                           sharex=True, sharey="row", squeeze=False)
    lines = [f"# Energy spectra, decaying turbulence, L/Δx = {L_dx}", "",
             "Made by `python validation/decaying_turbulence/spectra_fig.py --L-dx "
             f"{L_dx}`. Slope: least squares of log E on log n over 6 ≤ n ≤ {L_dx / 8:g} "
             "(k_0 < k < k_R/2); band share: energy in k_R/2 < k < k_R over the total.", "",
             "| scheme | Re | tU/L | slope (direct range) | band share k_R/2…k_R | Parseval residual |",
             "|---|---|---|---|---|---|"]
    for r, Re in enumerate(RES):
        for c, t in enumerate(TIMES):
            axx = ax[r, c]
            for s in SCHEMES:
                d = run_dir(s, Re, L_dx)
                if not (d / "particles.pvd").exists():
                    continue
                got = spectrum(d, t, L_dx)
                if got is None:
                    continue
                E, res = got
                n = np.arange(E.size)
                axx.loglog(n[1:], E[1:] / (2 * np.pi), label=LABEL[s])
                fit = (n >= 6) & (n <= L_dx / 8) & (E > 0)
                slope = np.polyfit(np.log(n[fit]), np.log(E[fit]), 1)[0]
                band = E[(n > n_R / 2) & (n < n_R)].sum() / E[1:].sum()
                lines.append(f"| {s} | {Re:.0e} | {t:g} | {slope:.2f} | {band:.2e} | {res:.1e} |")
            # guide lines anchored at n_0 on an arbitrary level, the seed's way
            ref = 1e-2
            ni = np.linspace(1, N0, 10)
            nd = np.linspace(N0, n_R, 10)
            axx.loglog(ni, ref * (ni / N0) ** (-5 / 3), "--", color="orange", lw=1)
            axx.loglog(nd, ref * (nd / N0) ** (-3.0), "--", color="green", lw=1)
            axx.axvline(n_R, color="k", lw=0.8, ls=":")
            axx.set_title(f"Re = {Re:.0e}, tU/L = {t:g}")
            axx.set_ylim(1e-9, 1)
            axx.grid(alpha=0.3, which="both")
            if r == len(RES) - 1:
                axx.set_xlabel("kL/(2π)")
            if c == 0:
                axx.set_ylabel("E(k)/U²L")
    ax[0, 0].legend(fontsize=8)
    fig.suptitle(f"Energy spectra, L/Δx = {L_dx} (orange k^-5/3, green k^-3, dotted k_R)")
    fig.tight_layout()
    fig.savefig(HERE / f"spectra_Ldx{L_dx}.png", dpi=110)
    (HERE / f"spectra_Ldx{L_dx}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
