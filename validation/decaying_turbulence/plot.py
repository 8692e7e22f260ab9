"""Figures and tables of the decaying-turbulence runs made by run.py.

    python validation/decaying_turbulence/plot.py               # L/dx = 150
    python validation/decaying_turbulence/plot.py --L-dx 300

Writes, next to this file:
  histories_Ldx<N>.png   E_K/E_K(0), enstrophy Z/Z(0) and dt against tU/L, the three schemes,
                          Re = 1e4 and 1e6
  pressure_t3_Ldx<N>.png p/(rho0 U^2) at tU/L = 3, schemes side by side, one colour scale per Re
  results_Ldx<N>.md      per run: steps, wall time, dt range and binding limits, E_K and Z at
                          tU/L = 1, 2, 3, 5, and the pressure-noise share
  data/*.csv             the numbers behind the figures

Pressure noise: p is interpolated to the N_g = L/dx periodic grid by MLS (lesph.mls, the
spec §9.2 operator), its mean removed, and the share of its variance at |k| > k_R/2 is reported,
k_R = 2 pi / R, R = 4 dx.  In integer wavenumbers n = kL/(2 pi) the threshold is
n > L/(8 dx) (18.75 at L/dx = 150); the initial 8x8 Taylor-Green pressure sits at n = 8, and the
turbulent pressure spectrum falls steeply, so what lies above k_R/2 is mostly particle noise.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from lesph import io
from lesph.domain import Box
from lesph.mls import mls_to_grid
from lesph.spectra import variance_share_above

from run import HERE, RES, SCHEMES, run_dir

LABEL = {"ql_delta_les": "QL-δ-LES-SPH", "delta_les": "δ-LES-SPH", "sps": "SPS (D&R 2006)"}


def series(d: Path) -> dict[str, np.ndarray]:
    rows = list(csv.DictReader(open(d / "timeseries.csv")))
    out = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "dt_limit"}
    out["dt_limit"] = np.array([r["dt_limit"] for r in rows])
    return out


def rule_steps(q: dict) -> np.ndarray:
    """Mask of the steps whose dt is the rule's: not the initial row, not a step shortened to
    land on a snapshot time or t_end."""
    free = np.array(["snapshot" not in n and "t_end" not in n for n in q["dt_limit"]])
    free[0] = False
    return free


def snapshot_at(d: Path, t: float):
    for time, rel in io.PVDIndex(d / "particles.pvd").entries:
        if abs(time - t) < 1e-9:
            return io.read_vtp(d / rel)
    return None


def grid_field(d: Path, t: float, L_dx: int, name: str):
    """Field ``name`` of the snapshot at time t, MLS-interpolated to the L_dx^2 periodic grid of
    the unit box (R = 4 dx); None when the run has no snapshot at t.  Vectors: x, y components."""
    snap = snapshot_at(d, t)
    if snap is None:
        return None
    x, f = snap
    v = f[name][:2] if f[name].ndim == 2 else f[name]
    box = Box((0.0, 0.0), (1.0, 1.0), (True, True))
    return mls_to_grid(x[:2], f["V"], v, box, L_dx, 4.0 / L_dx)


def noise_share(pg: np.ndarray, L_dx: int) -> float:
    """Share of the variance of p at |n| > n_R/2, n_R = L/R = L_dx/4 (integer wavenumbers n)."""
    return variance_share_above(pg, L_dx / 8)


def main(argv=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--L-dx", type=int, default=150)
    args = ap.parse_args(argv)
    L_dx = args.L_dx
    runs = {(s, Re): run_dir(s, Re, L_dx) for s in SCHEMES for Re in RES}
    runs = {k: d for k, d in runs.items() if (d / "timeseries.csv").exists()}
    if not runs:
        raise SystemExit(f"no runs in {HERE / 'runs'} for L/dx = {L_dx}: run run.py first")
    ser = {k: series(d) for k, d in runs.items()}
    ser = {k: q for k, q in ser.items() if len(q["t"]) > 1}
    (HERE / "data").mkdir(exist_ok=True)

    # -- histories
    fig, ax = plt.subplots(3, 2, figsize=(10, 9), sharex=True)
    for c, Re in enumerate(RES):
        for s in SCHEMES:
            if (s, Re) not in ser:
                continue
            q = ser[(s, Re)]
            ax[0, c].plot(q["t"], q["E_K"] / q["E_K"][0], label=LABEL[s])
            if "enstrophy" in q:
                ax[1, c].plot(q["t"], q["enstrophy"] / q["enstrophy"][0], label=LABEL[s])
            free = rule_steps(q)
            ax[2, c].semilogy(q["t"][free], q["dt"][free], lw=0.7, label=LABEL[s])
        ax[0, c].set_title(f"Re = {Re:.0e}, L/Δx = {L_dx}")
        ax[0, c].set_ylabel("E_K / E_K(0)")
        ax[1, c].set_ylabel("Z / Z(0)")
        ax[2, c].set_ylabel("Δt U/L")
        ax[2, c].set_xlabel("tU/L")
        for a in ax[:, c]:
            a.grid(alpha=0.3)
        ax[0, c].legend()
    fig.tight_layout()
    fig.savefig(HERE / f"histories_Ldx{L_dx}.png", dpi=120)
    plt.close(fig)
    for (s, Re), q in ser.items():
        cols = [k for k in ("t", "step", "dt", "E_K", "E_C", "enstrophy", "u_max") if k in q]
        with open(HERE / "data" / f"series_{s}_Re{Re:g}_Ldx{L_dx}.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(cols + ["dt_limit"])
            for i in range(len(q["t"])):
                w.writerow([repr(float(q[k][i])) for k in cols] + [q["dt_limit"][i]])

    # -- pressure at tU/L = 3
    pg = {k: grid_field(d, 3.0, L_dx, "p") for k, d in runs.items()}
    fig, ax = plt.subplots(2, 3, figsize=(13, 8.4), squeeze=False)
    for r, Re in enumerate(RES):
        avail = [pg[(s, Re)] for s in SCHEMES if pg.get((s, Re)) is not None]
        # one scale per row: the median over schemes of the 99.5th percentile of |p'|, so that
        # one very noisy field saturates instead of washing the others out
        vmax = float(np.median([np.nanpercentile(np.abs(g - g.mean()), 99.5) for g in avail])) \
            if avail else 1.0
        for c, s in enumerate(SCHEMES):
            a = ax[r, c]
            a.set_xticks([])
            a.set_yticks([])
            g = pg.get((s, Re))
            if g is None:
                a.set_title(f"{LABEL[s]}, Re = {Re:.0e}: no t = 3 snapshot")
                continue
            im = a.imshow((g - g.mean()).T, origin="lower", extent=(0, 1, 0, 1), cmap="RdBu_r",
                          vmin=-vmax, vmax=vmax)
            a.set_title(f"{LABEL[s]}, Re = {Re:.0e}\nnoise share {noise_share(g, L_dx):.2g}")
        fig.colorbar(im, ax=ax[r].tolist(), shrink=0.8, extend="both",
                     label="(p − ⟨p⟩)/(ρ0 U²)")
    fig.suptitle(f"Pressure at tU/L = 3, L/Δx = {L_dx} (MLS to the {L_dx}² grid)")
    fig.savefig(HERE / f"pressure_t3_Ldx{L_dx}.png", dpi=110)
    plt.close(fig)

    # -- table
    lines = [f"# Decaying turbulence, L/Δx = {L_dx} (N = {L_dx ** 2})", "",
             "| scheme | Re | t reached | steps | wall (s) | dt min … max | binding limit (share "
             "of steps) | E_K/E_K(0) at t = 1, 2, 3, 5 | Z/Z(0) at t = 1, 2, 3, 5 | p' rms at t = 3 "
             "| p noise share at t = 3 |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for (s, Re), q in sorted(ser.items(), key=lambda kv: (kv[0][1], SCHEMES.index(kv[0][0]))):
        lim = {}
        for name in q["dt_limit"][1:]:
            first = name.split(",")[0]
            lim[first] = lim.get(first, 0) + 1
        tot = sum(lim.values()) or 1
        lims = ", ".join(f"{k} {v / tot:.0%}" for k, v in sorted(lim.items(), key=lambda kv: -kv[1]))

        def at(key, ts=(1, 2, 3, 5)):
            if key not in q:
                return "–"
            # rows are every series_every steps: interpolate linearly in t
            return ", ".join(f"{np.interp(t, q['t'], q[key]) / q[key][0]:.4f}"
                             if t <= q["t"][-1] else "–" for t in ts)

        g = pg.get((s, Re))
        dt = q["dt"][rule_steps(q)]
        p_cols = f"{np.std(g):.4f} | {noise_share(g, L_dx):.4f}" if g is not None else "– | –"
        lines.append(
            f"| {s} | {Re:.0e} | {q['t'][-1]:.3f} | {int(q['step'][-1])} | {q['wall_s'][-1]:.0f}"
            f" | {dt.min():.2e} … {dt.max():.2e} | {lims} | {at('E_K')} | "
            f"{at('enstrophy')} | {p_cols} |")
    (HERE / f"results_Ldx{L_dx}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
