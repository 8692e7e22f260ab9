"""Circular Couette flow (examples/taylor_couette.py, a rotating wall body on the public case
API): the velocity field and the torques on both cylinders against the exact steady flow at
gap/dx = 10, 20, 40, with the convergence order, for the Monaghan-Gingold and the Morris viscous
operator of delta_sph.

Usage (from the repository root, after `pip install -e .`):

    python validation/taylor_couette/run.py                   # both operators, gap/dx 10 20 40
    python validation/taylor_couette/run.py --res 10 20 --operators morris --threads 1
    python validation/taylor_couette/run.py --table           # the table and figure from runs/

Each run is ``lesph run examples/taylor_couette.py`` (delta_sph with particle shifting,
R2/R1 = 2, Re = 5, Ma 0.1, from the exact state at t = 0 to t = 3, five relaxation times (R2 - R1)^2 / (pi^2 nu) of the gap, snapshots
every 0.25) in runs/<operator>_<res>/ under this folder (not in git).  The error at a snapshot is
max_f |u_f - u(x_f)| / (Omega R1) over the fluid particles (and its RMS); the table gives the
largest over the run and the last, the torques' errors against -4 pi mu B (their mean over the
last third of the run, and how far the series strays from it there), and the order
log2(e(n) / e(2n)).  data/<operator>_<res>.csv holds (t, L_inf, RMS) and data/series_... the
torques.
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

EXAMPLE = ROOT / "examples" / "taylor_couette.py"
OPERATORS = ("monaghan_gingold", "morris")


def example():
    return module(EXAMPLE)


def run(operator: str, res: int, threads: int) -> Path:
    return run_once(EXAMPLE, HERE / "runs" / f"{operator}_{res}",
                    {"taylor_couette.gap_dx": res, "delta_sph.viscous_operator": operator},
                    threads)


def profile_error(ex, q, x, u) -> float:
    """max over rings of width dx of |<u_theta> - (A <r> + B / <r>)| / (Omega R1), the means
    over the fluid particles in each ring: the error of the azimuthal mean profile."""
    dx = (q["R2"] - q["R1"]) / q["gap_dx"]
    r = np.hypot(x[0], x[1])
    ut = (x[0] * u[1] - x[1] * u[0]) / r
    ring = np.floor((r - q["R1"]) / dx).astype(int)
    A, B = ex.coefficients(q)
    e = 0.0
    for k in np.unique(ring):
        m = ring == k
        rm = r[m].mean()
        e = max(e, abs(ut[m].mean() - (A * rm + B / rm)))
    return e / (q["Omega"] * q["R1"])


def collect(operator: str, res: int, out: Path) -> dict:
    from lesph.results import Results
    ex = example()
    p = {k: prm.default for k, prm in ex.case.PARAMS.items()} | {"gap_dx": res}
    s = ex.setup(p)
    q = dict(p, nu=s.nu)
    U = p["Omega"] * p["R1"]
    rows = []
    run = Results(out)
    for t, pts, d in run.snapshots():
        fl = d["kind"] == 0
        x, u = pts[:2, fl], d["velocity"][:2, fl]
        e = np.linalg.norm(u - ex.exact_velocity(q, x), axis=0) / U
        rows.append((float(t), e.max(), math.sqrt(np.mean(e * e)), profile_error(ex, q, x, u)))
    rows = np.array(rows)
    series = run.series
    T = ex.torque(q)
    last = series["t"] >= series["t"][-1] * 2 / 3
    Mi, Mo = series["inner_Mz"][last], series["outer_Mz"][last]
    DATA.mkdir(exist_ok=True)
    np.savetxt(DATA / f"{operator}_{res}.csv", rows, delimiter=",",
               header="t,L_inf,rms,profile_L_inf", comments="", fmt="%.8g")
    np.savetxt(DATA / f"series_{operator}_{res}.csv",
               np.c_[series["t"], series["inner_Mz"], series["inner_Mpz"], series["outer_Mz"]],
               delimiter=",", header="t,inner_Mz,inner_Mpz,outer_Mz", comments="", fmt="%.8g")
    return {"Linf_max": rows[1:, 1].max(), "Linf_end": rows[-1, 1], "rms_max": rows[1:, 2].max(),
            "rms_end": rows[-1, 2], "prof_max": rows[1:, 3].max(), "prof_end": rows[-1, 3],
            "inner": Mi.mean() / T - 1, "outer": -Mo.mean() / T - 1,
            "stray": max(np.abs(Mi / Mi.mean() - 1).max(), np.abs(Mo / Mo.mean() - 1).max())}


def table(results: dict) -> str:
    lines = ["| operator | gap/Δx | RMS of u, max over t | at t = 3 | order | ring-mean profile "
             "L∞, max over t | at t = 3 | order | particle L∞ at t = 3 | inner torque | "
             "outer torque | order (inner) | stray |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for op in OPERATORS:
        res = sorted(r for (o, r) in results if o == op)
        for i, r in enumerate(res):
            v = results[(op, r)]
            o_rms = o_prof = o_t = ""
            if i > 0 and res[i - 1] * 2 == r:
                w = results[(op, res[i - 1])]
                o_rms = f"{math.log2(w['rms_end'] / v['rms_end']):.2f}"
                o_prof = f"{math.log2(w['prof_end'] / v['prof_end']):.2f}"
                o_t = f"{math.log2(abs(w['inner']) / abs(v['inner'])):.2f}"
            lines.append(f"| {op} | {r} | {v['rms_max']:.2e} | {v['rms_end']:.2e} | {o_rms} | "
                         f"{v['prof_max']:.2e} | {v['prof_end']:.2e} | {o_prof} | "
                         f"{v['Linf_end']:.2e} | {100 * v['inner']:+.2f} % | "
                         f"{100 * v['outer']:+.2f} % | {o_t} | {v['stray']:.1e} |")
    return "\n".join(lines)


def figure(results: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(14, 4))
    for op, mk in zip(OPERATORS, "os"):
        res = sorted(r for (o, r) in results if o == op)
        if not res:
            continue
        a.loglog(res, [results[(op, r)]["rms_end"] for r in res], mk + "-",
                 label=f"{op}: RMS of u")
        a.loglog(res, [results[(op, r)]["prof_end"] for r in res], mk + "-.",
                 label=f"{op}: ring-mean profile")
        a.loglog(res, [abs(results[(op, r)]["inner"]) for r in res], mk + "--",
                 label=f"{op}: inner torque")
        a.loglog(res, [abs(results[(op, r)]["outer"]) for r in res], mk + ":",
                 label=f"{op}: outer torque")
        for r in res:
            d = np.loadtxt(DATA / f"series_{op}_{r}.csv", delimiter=",", skiprows=1)
            b.plot(d[:, 0], d[:, 1], label=f"{op} {r}: inner")
            b.plot(d[:, 0], -d[:, 3], ":", label=f"{op} {r}: −outer")
    r0 = np.array([10, 40])
    a.loglog(r0, 0.05 * (r0 / 10.0) ** -1.0, "k:", label="order 1")
    a.set_xlabel("(R2 − R1)/Δx")
    a.set_ylabel("error")
    a.legend(fontsize=7)
    ex = example()
    p = {k: prm.default for k, prm in ex.case.PARAMS.items()}
    q = dict(p, nu=ex.setup(p | {"gap_dx": 10}).nu)
    b.axhline(ex.torque(q), color="k", ls="--", label="−4πμB")
    b.set_xlabel("t")
    b.set_ylabel("torque on the inner cylinder (N m/m)")
    b.set_ylim(1.15 * ex.torque(q), 0.6 * ex.torque(q))
    b.legend(fontsize=6)
    fine = [(op, r) for (op, r) in results if op == OPERATORS[0]]
    if fine:
        op, r = max(fine, key=lambda k: k[1])
        from lesph.results import Results
        _, pts, d = Results(HERE / "runs" / f"{op}_{r}").snapshot()
        fl = d["kind"] == 0
        x, u = pts[:2, fl], d["velocity"][:2, fl]
        rad = np.hypot(x[0], x[1])
        c.plot(rad, (x[0] * u[1] - x[1] * u[0]) / rad, ",", alpha=0.5, label=f"{op} {r}, t = 3")
        rr = np.linspace(p["R1"], p["R2"], 200)
        A, B = ex.coefficients(q)
        c.plot(rr, A * rr + B / rr, "k-", label="A r + B/r")
        c.set_xlabel("r")
        c.set_ylabel("u_θ")
        c.legend(fontsize=7)
    fig.suptitle("Circular Couette flow, R2/R1 = 2, Re = 5 (delta_sph with shifting, inner cylinder turning)")
    fig.tight_layout()
    fig.savefig(HERE / "taylor_couette.png", dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--res", type=int, nargs="+", default=[10, 20, 40])
    ap.add_argument("--operators", nargs="+", default=list(OPERATORS), choices=OPERATORS)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--table", action="store_true",
                    help="only print the table and remake the figure from runs/")
    a = ap.parse_args()
    results = {}
    for op in a.operators:
        for r in a.res:
            out = HERE / "runs" / f"{op}_{r}"
            if not a.table:
                out = run(op, r, a.threads)
            if (out / "timeseries.csv").exists():
                results[(op, r)] = collect(op, r, out)
    print(table(results))
    figure(results)


if __name__ == "__main__":
    main()
