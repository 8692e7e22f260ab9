"""Taylor-Green vortex (n = 2 cells, Re = 100) against the exact decay, any scheme.

Usage (from the repository root, after `pip install -e .`):

    python validation/taylor_green/run_tg.py                 # L/dx = 100 and 200, to tU/L = 2
    python validation/taylor_green/run_tg.py --res 50 100    # other resolutions
    python validation/taylor_green/run_tg.py --scheme sps    # any scheme
    python validation/taylor_green/run_tg.py --operator morris  # Morris's viscous operator
    python validation/taylor_green/run_tg.py --table         # results_all.md from data/

Writes, next to this script: data/tg_<scheme>_<res>.csv (the run's time series),
results_<scheme>.md (table of errors) and tg_decay_<scheme>.png (max|u| and E_K against the exact solution).
Metrics (as PySPH's taylor_green example): L_inf(t) = |max|u| - U e^{bt}| / (U e^{bt}),
b = -8 pi^2 / Re; kinetic-energy error (E_K - E_exact) / E_exact.
Run time: about 1 min (L/dx = 100) and 6 min (L/dx = 200) on 2 cores.
"""

from __future__ import annotations

import argparse
import math
import shutil
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def variant(scheme: str, operator: str | None) -> str:
    """The name of a run's files: the scheme, with +morris for Morris's viscous operator."""
    return scheme if operator is None else f"{scheme}+{operator}"


def run(scheme: str, res: int, t_end: float, Re: float, work: Path,
        threads: int = 0, operator: str | None = None) -> tuple[dict, float]:
    from lesph.runconfig import resolve
    from lesph.app import start
    from lesph.schemes import operator_settings
    ops = {} if operator is None else operator_settings(scheme, operator)
    params = resolve({"case": "taylor_green", "scheme": scheme, scheme: ops,
                      "taylor_green": {"cells": 2, "Re": Re, "L_dx": res, "start": "lattice"},
                      "time": {"t_end": t_end},
                      "output": {"snapshot_every": 0.5, "checkpoint_every": 0.0},
                      "numerics": {"threads": threads}})
    name = variant(scheme, operator)
    d = work / f"tg_{name}_{res}"
    shutil.rmtree(d, ignore_errors=True)
    t0 = time.perf_counter()
    sim = start(params, d, progress=True)
    wall = time.perf_counter() - t0
    cols = sim.series_columns()
    data = {c: np.array([float(r[k]) if c != "dt_limit" else 0.0 for r in sim.series])
            for k, c in enumerate(cols)}
    (HERE / "data").mkdir(exist_ok=True)
    shutil.copy(d / "timeseries.csv", HERE / "data" / f"tg_{name}_{res}.csv")
    return data, wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--res", type=int, nargs="+", default=[100, 200])
    ap.add_argument("--scheme", default="delta_sph")
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--Re", type=float, default=100.0)
    ap.add_argument("--work", default="runs/validation")
    ap.add_argument("--threads", type=int, default=0, help="0 = all cores")
    ap.add_argument("--operator", choices=("morris",), default=None,
                    help="the viscous operator (default: the scheme's own)")
    ap.add_argument("--table", action="store_true",
                    help="only write results_all.md from the data/ of earlier runs")
    a = ap.parse_args()
    if a.table:
        return summary(a.Re)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    b = -8 * math.pi ** 2 / a.Re
    rows = []
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    tt = np.linspace(0, a.t_end, 200)
    ax[0].plot(tt, np.exp(b * tt), "k-", label="exact")
    ax[1].plot(tt, np.exp(2 * b * tt), "k-", label="exact")
    for res in a.res:
        d, wall = run(a.scheme, res, a.t_end, a.Re, Path(a.work), a.threads, a.operator)
        t = d["t"]
        umax_ex = np.exp(b * t)
        linf = np.abs(d["u_max"] - umax_ex) / umax_ex
        ek_ex = 0.25 * np.exp(2 * b * t)
        ek_err = (d["E_K"] - ek_ex) / ek_ex
        rows.append((res, res * res, int(d["step"][-1]), linf[-1], linf.max(), ek_err[-1],
                     np.abs(ek_err).max(), d["rho_max"][-1] - d["rho_min"][-1], wall))
        ax[0].plot(t, d["u_max"], label=f"L/dx = {res}")
        ax[1].plot(t, d["E_K"] / 0.25, label=f"L/dx = {res}")
    name = variant(a.scheme, a.operator)
    ax[0].set(xlabel="tU/L", ylabel="max|u| / U", title=f"{name}, Taylor-Green Re = {a.Re:g}")
    ax[1].set(xlabel="tU/L", ylabel="E_K / E_K(0)")
    for x in ax:
        x.legend()
        x.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(HERE / f"tg_decay_{name}.png", dpi=120)
    lines = [f"# Taylor-Green, n = 2 cells, Re = {a.Re:g}, scheme {name}, to tU/L = {a.t_end:g}",
             "", "Command: `python validation/taylor_green/run_tg.py "
             f"--scheme {a.scheme} --res {' '.join(map(str, a.res))}"
             + (f" --operator {a.operator}" if a.operator else "") + "`", "",
             "| L/dx | N | steps | L_inf max|u| at t_end | max over t | E_K error at t_end | "
             "max over t | rho range at t_end | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.2%} | {r[4]:.2%} | {r[5]:+.2%} | "
                     f"{r[6]:.2%} | {r[7]:.4f} | {r[8]:.0f} |")
    text = "\n".join(lines) + "\n"
    (HERE / f"results_{name}.md").write_text(text)
    print(text)


SCHEMES = ["delta_sph", "ql_delta_les", "delta_les", "sps"]


def summary(Re: float) -> None:
    """One table of every scheme and resolution found in data/ (the runs' own time series)."""
    import csv
    b = -8 * math.pi ** 2 / Re
    lines = [f"# Taylor-Green, n = 2 cells, Re = {Re:g}: all schemes", "",
             "From `data/tg_<scheme>_<L/dx>.csv`, written by `run_tg.py --scheme S`; "
             "table by `run_tg.py --table`.", "",
             "| scheme | L/dx | steps | L_inf max|u| at t_end | max over t | E_K error at t_end | "
             "max over t | rho range at t_end | wall (s) |", "|---|---|---|---|---|---|---|---|---|"]
    for scheme in SCHEMES + [variant(s, "morris") for s in SCHEMES]:
        for f in sorted((HERE / "data").glob(f"tg_{scheme}_*.csv"),
                        key=lambda p: int(p.stem.rsplit("_", 1)[1])):
            rows = list(csv.DictReader(open(f)))
            t = np.array([float(r["t"]) for r in rows])
            um = np.array([float(r["u_max"]) for r in rows])
            ek = np.array([float(r["E_K"]) for r in rows])
            linf = np.abs(um - np.exp(b * t)) / np.exp(b * t)
            eke = (ek - 0.25 * np.exp(2 * b * t)) / (0.25 * np.exp(2 * b * t))
            r = rows[-1]
            lines.append(f"| {scheme} | {f.stem.rsplit('_', 1)[1]} | {r['step']} | {linf[-1]:.2%} |"
                         f" {linf.max():.2%} | {eke[-1]:+.2%} | {np.abs(eke).max():.2%} | "
                         f"{float(r['rho_max']) - float(r['rho_min']):.4f} | "
                         f"{float(r['wall_s']):.0f} |")
    text = "\n".join(lines) + "\n"
    (HERE / "results_all.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
