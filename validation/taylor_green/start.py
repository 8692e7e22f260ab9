"""The default case's start: lattice against packed particles, max|u| against the exact decay.

Usage (from the repository root, after `pip install -e .`):

    python validation/taylor_green/start.py                  # L/dx = 100 and 200, both starts
    python validation/taylor_green/start.py --table          # start.md and start.png from data/

Runs the embedded default case (`lesph run`: Taylor-Green n = 2, Re = 100, ql_delta_les, to
tU/L = 2) with taylor_green.start = lattice and packed at each resolution, keeps each time series
as data/start_<start>_<L_dx>.csv, and writes start.md (the error of max|u| against
U exp(-2 nu k^2 t) at tU/L = 2 and its largest magnitude over the run, the time of that, the
wall time) and start.png (the error against time).
Run time: about 1 min (L/dx = 100) and 8 min (L/dx = 200) per run on 2 cores, plus the packing
of a resolution the first time (cached afterwards).
"""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
STARTS = ("lattice", "packed")


def run(start: str, res: int, work: Path, threads: int) -> float:
    from lesph.app import start as start_run
    from lesph.runconfig import resolve
    params = resolve({"taylor_green": {"L_dx": res, "start": start},
                      "numerics": {"threads": threads}})
    d = work / f"start_{start}_{res}"
    shutil.rmtree(d, ignore_errors=True)
    t0 = time.perf_counter()
    start_run(params, d, progress=True)
    wall = time.perf_counter() - t0
    (HERE / "data").mkdir(exist_ok=True)
    shutil.copy(d / "timeseries.csv", HERE / "data" / f"start_{start}_{res}.csv")
    (HERE / "data" / f"start_{start}_{res}.wall").write_text(f"{wall:.1f}\n")
    return wall


def errors(start: str, res: int):
    """(t, max|u| error, steps, wall) of a finished run's time series."""
    from lesph.cases import taylor_green as tg
    from lesph.report.data import read_series
    from lesph.runconfig import resolve
    p = resolve({"taylor_green": {"L_dx": res, "start": start}})["taylor_green"]
    s = read_series(HERE / "data" / f"start_{start}_{res}.csv")
    wall = float((HERE / "data" / f"start_{start}_{res}.wall").read_text())
    return s["t"], tg.umax_errors(p, tg.setup(p), s["t"], s["u_max"]), int(s["step"][-1]), wall


def table(resolutions) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    lines = ["# The default case's start (Taylor–Green n = 2, Re = 100, `ql_delta_les`)", "",
             "Made by `python validation/taylor_green/start.py`; error of max|u| against the "
             "exact U exp(−2νk²t).", "",
             "| start | L/Δx | steps | error at tU/L = 2 | largest over the run | at tU/L | wall (s) |",
             "|---|---|---|---|---|---|---|"]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for res in resolutions:
        for st in STARTS:
            t, e, steps, wall = errors(st, res)
            k = int(np.argmax(np.abs(e)))
            lines.append(f"| {st} | {res} | {steps} | {e[-1]:+.2%} | {e[k]:+.2%} | "
                         f"{t[k]:.3g} | {wall:.0f} |")
            ax.plot(t, 100 * e, ls="-" if st == "packed" else "--",
                    label=f"{st}, L/Δx = {res}")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("tU/L")
    ax.set_ylabel("max|u| / (U e^(−2νk²t)) − 1  (%)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Default case: lattice against packed start", fontsize=10)
    fig.tight_layout()
    fig.savefig(HERE / "start.png", dpi=120)
    (HERE / "start.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--res", type=int, nargs="+", default=[100, 200])
    ap.add_argument("--work", default="runs/validation")
    ap.add_argument("--threads", type=int, default=0, help="0 = all cores")
    ap.add_argument("--table", action="store_true", help="only redraw from data/")
    a = ap.parse_args()
    if not a.table:
        for res in a.res:
            for st in STARTS:
                print(f"{st} {res}: {run(st, res, Path(a.work), a.threads):.0f} s")
    table(a.res)


if __name__ == "__main__":
    main()
