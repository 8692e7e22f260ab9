"""Free sloshing in a rectangular tank (sloshing_case.py here, walls, gravity and a free surface
on the public case API): the first mode's period against linear theory at H/dx = 20, 40, 80.

Usage (from the repository root, after `pip install -e .`):

    python validation/sloshing/run.py                         # H/dx 20 40 80
    python validation/sloshing/run.py --res 20 40 --threads 1
    python validation/sloshing/run.py --table                 # the table and figure from runs/

Each run is ``lesph run validation/sloshing/sloshing_case.py`` (L = 2H, H = 0.5 m, the surface tilted by
a = 0.05 H into the first mode, delta_sph, three linear periods) in runs/<res>/ under this
folder (not in git).  The period is that of the sinusoid fitting the left wall's pressure at
mid-depth best (sloshing_case.py, ``measured_period``), against 2 pi / omega with
omega^2 = g k tanh(k H), k = pi / L; the table also gives the amplitude of the fitted wave
relative to its first cycle's (the damping over three periods).  data/<res>.csv holds the
probe's series.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
DATA = HERE / "data"
sys.path.insert(0, str(HERE.parent))
from casefile_runs import module, run_once  # noqa: E402

EXAMPLE = HERE / "sloshing_case.py"


def example():
    return module(EXAMPLE)


def run(res: int, threads: int) -> Path:
    return run_once(EXAMPLE, HERE / "runs" / str(res),
                    {"sloshing.H_dx": res, "output.snapshot_every": 0.6}, threads)


def collect(res: int, out: Path) -> dict:
    from lesph import io as lio
    ex = example()
    p = {k: prm.default for k, prm in ex.case.PARAMS.items()} | {"H_dx": res}
    cols, rows = lio.read_csv(out / "timeseries.csv")
    t = np.array([r[cols.index("t")] for r in rows])
    q = np.array([r[cols.index("p_left")] for r in rows])
    DATA.mkdir(exist_ok=True)
    np.savetxt(DATA / f"{res}.csv", np.c_[t, q], delimiter=",", header="t,p_left",
               comments="", fmt="%.10g")
    T = ex.linear_period(p)
    Tm = ex.measured_period(t, q, T)
    first, last = t <= Tm, t >= t[-1] - Tm
    amp = (np.ptp(q[last]) / np.ptp(q[first])) if first.any() and last.any() else math.nan
    return {"T": Tm, "T_lin": T, "amp": amp, "steps": int(rows[-1][cols.index("step")])}


def table(results: dict) -> str:
    lines = ["| H/Δx | steps | period (s) | linear theory (s) | error | wall-pressure swing, last "
             "period / first |", "|---|---|---|---|---|---|"]
    for r in sorted(results):
        v = results[r]
        lines.append(f"| {r} | {v['steps']} | {v['T']:.5f} | {v['T_lin']:.5f} | "
                     f"{100 * (v['T'] / v['T_lin'] - 1):+.2f} % | {v['amp']:.3f} |")
    return "\n".join(lines)


def figure(results: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4))
    for r in sorted(results):
        d = np.loadtxt(DATA / f"{r}.csv", delimiter=",", skiprows=1)
        ax.plot(d[:, 0], d[:, 1] / 1000.0, lw=0.8,
                label=f"H/Δx {r}: T = {results[r]['T']:.4f} s")
    T = next(iter(results.values()))["T_lin"]
    for k in range(1, 4):
        ax.axvline(k * T, color="k", ls=":", lw=0.8)
    ax.set_xlabel("t (s); dotted: multiples of the linear period")
    ax.set_ylabel("p on the left wall at mid-depth (kPa)")
    ax.set_title("Free sloshing, first mode, a = 0.05 H, L = 2H (delta_sph)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / "sloshing.png", dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--res", type=int, nargs="+", default=[20, 40, 80])
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--table", action="store_true", help="only print the table and remake the "
                    "figure from runs/")
    a = ap.parse_args()
    results = {}
    for r in a.res:
        out = HERE / "runs" / str(r)
        if not a.table:
            out = run(r, a.threads)
        if (out / "timeseries.csv").exists():
            results[r] = collect(r, out)
    print(table(results))
    if results:
        figure(results)


if __name__ == "__main__":
    main()
