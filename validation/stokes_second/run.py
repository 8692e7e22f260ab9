"""Stokes' second problem (examples/stokes_second.py, a moving wall body on the public case
API): the velocity profile against the exact periodic state at H/dx = 20, 40, 80 over three
periods, with the convergence order, for the Monaghan-Gingold and the Morris viscous operator of
delta_sph.

Usage (from the repository root, after `pip install -e .`):

    python validation/stokes_second/run.py                    # both operators, H/dx 20 40 80
    python validation/stokes_second/run.py --res 20 40 --operators morris --threads 1
    python validation/stokes_second/run.py --table            # the table and figure from runs/

Each run is ``lesph run examples/stokes_second.py`` (penetration depth delta = H/4, Ma 0.1,
from the exact state at t = 0 to t = 3T, snapshots every T/16) in runs/<operator>_<res>/ under
this folder (not in git).  The error at a snapshot is max_f |u_x,f - u(y_f, t)| / U over the
fluid particles; the table gives its maximum over the run and its mean over the last period,
the moving wall's velocity error max |u_w - U cos(omega t)| / U, and the order
log2(e(H/dx) / e(2 H/dx)) of the maximum.  data/<operator>_<res>.csv holds (t, error).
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

EXAMPLE = ROOT / "examples" / "stokes_second.py"
OPERATORS = ("monaghan_gingold", "morris")


def example():
    return module(EXAMPLE)


def run(operator: str, res: int, threads: int) -> Path:
    return run_once(EXAMPLE, HERE / "runs" / f"{operator}_{res}",
                    {"stokes_second.H_dx": res, "delta_sph.viscous_operator": operator,
                     "output.snapshot_every": 0.0625}, threads)


def snapshots(out: Path):
    from lesph.results import Results
    return Results(out).snapshots()


def collect(operator: str, res: int, out: Path) -> dict:
    ex = example()
    p = {k: prm.default for k, prm in ex.case.PARAMS.items()} | {"H_dx": res}
    omega = 2 * math.pi / p["T"]
    rows, wall = [], 0.0
    for t, pts, d in snapshots(out):
        fl = d["kind"] == 0
        e = np.abs(d["velocity"][0, fl] - ex.exact(p, pts[1, fl], t)).max() / p["U"]
        moving = d["kind"] == 1
        moving &= pts[1] < 0.0
        wall = max(wall, np.abs(d["velocity"][0, moving] / p["U"] - math.cos(omega * t)).max())
        rows.append((t, e))
    rows = np.array(rows)
    DATA.mkdir(exist_ok=True)
    np.savetxt(DATA / f"{operator}_{res}.csv", rows, delimiter=",", header="t,Linf_over_U",
               comments="", fmt="%.8g")
    last = rows[:, 0] > rows[-1, 0] - p["T"]
    return {"max": rows[1:, 1].max(), "last": rows[last, 1].mean(), "wall": wall,
            "t_end": rows[-1, 0]}


def table(results: dict) -> str:
    lines = ["| operator | H/Δx | max L∞/U over 0 < t ≤ 3T | order | mean over the last period | "
             "wall max \\|u_w/U − cos ωt\\| |", "|---|---|---|---|---|---|"]
    for op in OPERATORS:
        res = sorted(r for (o, r) in results if o == op)
        for i, r in enumerate(res):
            v = results[(op, r)]
            order = ""
            if i > 0 and res[i - 1] * 2 == r:
                order = f"{math.log2(results[(op, res[i - 1])]['max'] / v['max']):.2f}"
            lines.append(f"| {op} | {r} | {v['max']:.3e} | {order} | {v['last']:.3e} | "
                         f"{v['wall']:.1e} |")
    return "\n".join(lines)


def figure(results: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ex = example()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for op, ls in zip(OPERATORS, ("-", "--")):
        for r in sorted(r for (o, r) in results if o == op):
            d = np.loadtxt(DATA / f"{op}_{r}.csv", delimiter=",", skiprows=1)
            b.semilogy(d[1:, 0], d[1:, 1], ls, label=f"{op} H/Δx {r}")
    finest = max((r for (o, r) in results if o == "morris"), default=None)
    if finest is not None:
        p = {k: prm.default for k, prm in ex.case.PARAMS.items()} | {"H_dx": finest}
        y = np.linspace(0, p["H"], 200)
        snaps = list(snapshots(HERE / "runs" / f"morris_{finest}"))
        for t, pts, d in snaps[-16::4]:
            fl = d["kind"] == 0
            line, = a.plot(ex.exact(p, y, t), y, lw=1)
            a.plot(d["velocity"][0, fl], pts[1, fl], ".", ms=1.5, color=line.get_color(),
                   label=f"t/T = {t:.3g}")
        a.set_title(f"morris, H/Δx = {finest}: particles and the exact state (lines)")
    a.set_xlabel("u_x / U")
    a.set_ylabel("y / H")
    a.legend(fontsize=7)
    b.set_xlabel("t / T")
    b.set_ylabel("max_f |u_x − u| / U")
    b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "stokes_second.png", dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--res", type=int, nargs="+", default=[20, 40, 80])
    ap.add_argument("--operators", nargs="+", default=list(OPERATORS), choices=OPERATORS)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--table", action="store_true", help="only print the table and remake the "
                    "figure from runs/")
    a = ap.parse_args()
    results = {}
    for op in a.operators:
        for r in a.res:
            out = HERE / "runs" / f"{op}_{r}"
            if not a.table:
                out = run(op, r, a.threads)
            if (out / "particles.pvd").exists():
                results[(op, r)] = collect(op, r, out)
    print(table(results))
    figure(results)


if __name__ == "__main__":
    main()
