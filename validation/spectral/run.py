"""Run the pseudo-spectral reference (ns2d.py) and write its time series and spectra.

    python validation/spectral/run.py --N 256 --eps 1e-10 1e-8 1e-6 1e-4 1e-2   # amplitude scan
    python validation/spectral/run.py --N 512 --eps 1e-4                        # the reference

Per (N, Re, eps, seed), in validation/spectral/data/:
  ns2d_N<N>_Re<Re>_eps<eps>_seed<s>_series.csv    t, E/E0, Z/Z0, share of the energy outside the
                                                  four Taylor-Green modes (+-4, +-4)
  ns2d_N<N>_Re<Re>_eps<eps>_seed<s>_spectra.csv   n, then E(n)/U^2 and Z(n) at each output time
and a line per run in transition.csv: t_tr, the first time the energy outside the Taylor-Green
modes exceeds half the total (linear interpolation between series rows), and the wall time.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

import ns2d
from lesph import spectra
from lesph.report import transition_time

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"


def name(N, Re, eps, seed):
    return f"ns2d_N{N}_Re{Re:.0e}_eps{eps:.0e}_seed{seed}"


def run(N, Re, eps, seed, t_end, every, spectra_at, log=print):
    s = ns2d.initial(N, Re, eps, seed)
    modes = spectra.taylor_green_modes(4)
    E0, Z0 = s.energy(), s.enstrophy()
    rows, specs = [], {}
    times = np.round(np.arange(0.0, t_end + every / 2, every), 10)
    t0, steps = time.time(), 0
    for t in times:
        steps += s.advance_to(float(t))
        u = s.velocity()
        rows.append((t, s.energy() / E0, s.enstrophy() / Z0,
                     1.0 - spectra.energy_share_in_modes(u, modes)))
        if any(abs(t - ts) < 1e-9 for ts in spectra_at):
            specs[float(t)] = (spectra.energy_spectrum(u), spectra.enstrophy_spectrum(u, s.L))
        if int(round(t / every)) % 20 == 0:
            log(f"N={N} eps={eps:.0e}: t = {t:.2f}  E/E0 = {rows[-1][1]:.4f}  outside TG = "
                f"{rows[-1][3]:.3e}  steps {steps}  {time.time() - t0:.0f} s")
    wall = time.time() - t0
    base = DATA / name(N, Re, eps, seed)
    with open(f"{base}_series.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "E_over_E0", "Z_over_Z0", "outside_tg"])
        w.writerows([[f"{v:.10g}" for v in r] for r in rows])
    with open(f"{base}_spectra.csv", "w", newline="") as f:
        w = csv.writer(f)
        ts = sorted(specs)
        w.writerow(["n"] + [f"E_t{t:g}" for t in ts] + [f"Z_t{t:g}" for t in ts])
        for n in range(N // 2 + 1):
            w.writerow([n] + [f"{specs[t][0][n]:.6e}" for t in ts]
                       + [f"{specs[t][1][n]:.6e}" for t in ts])
    t_tr = transition_time([r[0] for r in rows], [r[3] for r in rows])
    return t_tr, wall, steps


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, nargs="+", default=[256])
    ap.add_argument("--Re", type=float, default=1e4)
    ap.add_argument("--eps", type=float, nargs="+", default=[1e-4],
                    help="perturbation energy / Taylor-Green energy")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--every", type=float, default=0.05)
    ap.add_argument("--spectra-at", type=float, nargs="+", default=[1.0, 2.0, 3.0, 5.0])
    args = ap.parse_args(argv)
    DATA.mkdir(exist_ok=True)
    tr = DATA / "transition.csv"
    new = not tr.exists()
    for N in args.N:
        for eps in args.eps:
            t_tr, wall, steps = run(N, args.Re, eps, args.seed, args.t_end, args.every,
                                    args.spectra_at)
            print(f"N={N} Re={args.Re:g} eps={eps:g}: t_tr = {t_tr:.3f}, {steps} steps, "
                  f"{wall:.0f} s")
            with open(tr, "a", newline="") as f:
                w = csv.writer(f)
                if new:
                    w.writerow(["N", "Re", "eps", "seed", "t_tr", "steps", "wall_s"])
                    new = False
                w.writerow([N, f"{args.Re:g}", f"{eps:g}", args.seed, f"{t_tr:.4f}", steps,
                            f"{wall:.1f}"])


if __name__ == "__main__":
    main()
