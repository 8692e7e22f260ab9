"""Stokes flow through a square array of cylinders (examples/cylinder_array.py, the public case
API): the drag K = F / (mu U) against Sangani & Acrivos (1982) at L/dx = 20, 40, 80, with the
convergence order, for the Monaghan-Gingold and the Morris viscous operator of delta_sph.

Usage (from the repository root, after `pip install -e .`):

    python validation/cylinder_array/run.py                   # both operators, L/dx 20 40 80
    python validation/cylinder_array/run.py --res 20 40 --operators morris --threads 1
    python validation/cylinder_array/run.py --table           # the table and figure from runs/

Each run is ``lesph run examples/cylinder_array.py`` (solid fraction 0.2, Re = U L/nu = 0.02,
to t nu/L^2 = 0.3, steady to 1e-4 by 0.2) in runs/<operator>_<res>/ under this folder (not in
git); its time series (K from every row) goes to data/<operator>_<res>.csv.  K is
(F_probe + rho g pi a^2) / (mu U) (examples/cylinder_array.py, ``drag_coefficient``); the
table gives it at the end, its error against Sangani & Acrivos' 51.53, the largest change over
the last third of the run (steadiness), the force balance F_probe / sum_f m_f g, and the order
log2(e(L/dx) / e(2 L/dx)).  About 15 min on 2 cores for both operators.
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

EXAMPLE = ROOT / "examples" / "cylinder_array.py"
OPERATORS = ("monaghan_gingold", "morris")


def example():
    return module(EXAMPLE)


def run(operator: str, res: int, threads: int) -> Path:
    return run_once(EXAMPLE, HERE / "runs" / f"{operator}_{res}",
                    {"cylinder_array.L_dx": res, "delta_sph.viscous_operator": operator,
                     "output.snapshot_every": 0.3}, threads)


def collect(operator: str, res: int, out: Path) -> dict:
    from lesph.results import Results
    ex = example()
    p = {k: prm.default for k, prm in ex.case.PARAMS.items()} | {"L_dx": res}
    run = Results(out)
    series = {c: list(v) for c, v in run.series.items()}
    # K of every row but the first (the fluid at rest)
    series = {c: v[1:] for c, v in series.items()}
    t = np.array(series["t"])
    K = np.array([ex.drag_coefficient(p, {c: v[:n] for c, v in series.items()})["K_force"]
                  for n in range(1, len(t) + 1)])
    arrays = run.checkpoint()
    body = arrays["m"][arrays["kind"] == 0].sum() * p["g"]
    DATA.mkdir(exist_ok=True)
    np.savetxt(DATA / f"{operator}_{res}.csv", np.c_[t, K, series["cyl_Fx"], series["cyl_Fpx"],
                                                      series["P_x"]],
               delimiter=",", header="t,K,F_x,Fp_x,P_x", comments="", fmt="%.10g")
    last = t >= t[-1] * 2 / 3
    return {"K": K[-1], "steady": np.abs(K[last] / K[-1] - 1).max(),
            "balance": series["cyl_Fx"][-1] / body, "Fp": series["cyl_Fpx"][-1] / series["cyl_Fx"][-1],
            "K_ref": ex.SANGANI_ACRIVOS[p["phi"]]}


def table(results: dict) -> str:
    lines = ["| operator | L/Δx | K | K/K_SA − 1 | order | steady (last third) | F/Σm_f g | pressure share |",
             "|---|---|---|---|---|---|---|---|"]
    for op in OPERATORS:
        res = sorted(r for (o, r) in results if o == op)
        for i, r in enumerate(res):
            v = results[(op, r)]
            e = v["K"] / v["K_ref"] - 1
            order = ""
            if i > 0 and res[i - 1] * 2 == r:
                e0 = results[(op, res[i - 1])]["K"] / v["K_ref"] - 1
                order = f"{math.log2(abs(e0) / abs(e)):.2f}"
            lines.append(f"| {op} | {r} | {v['K']:.4g} | {100 * e:+.2f} % | {order} | "
                         f"{v['steady']:.1e} | {v['balance']:.5f} | {v['Fp']:.3f} |")
    return "\n".join(lines)


def figure(results: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for op, mk in zip(OPERATORS, "os"):
        res = sorted(r for (o, r) in results if o == op)
        if not res:
            continue
        e = [abs(results[(op, r)]["K"] / results[(op, r)]["K_ref"] - 1) for r in res]
        a.loglog(res, e, mk + "-", label=op)
        for r in res:
            d = np.loadtxt(DATA / f"{op}_{r}.csv", delimiter=",", skiprows=1)
            b.plot(d[:, 0], d[:, 1], label=f"{op} L/Δx {r}")
    r0 = np.array([20, 80])
    a.loglog(r0, 0.05 * (r0 / 20.0) ** -1.0, "k:", label="order 1")
    a.set_xlabel("L/Δx")
    a.set_ylabel("|K/K_SA − 1|")
    a.legend()
    b.axhline(51.53, color="k", ls="--", label="Sangani & Acrivos")
    b.set_xlabel("t ν/L²")
    b.set_ylabel("K = F/(μU)")
    b.set_ylim(40, 60)
    b.legend(fontsize=7)
    fig.suptitle("Stokes flow through a square array of cylinders, φ = 0.2 (delta_sph)")
    fig.tight_layout()
    fig.savefig(HERE / "cylinder_array.png", dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--res", type=int, nargs="+", default=[20, 40, 80])
    ap.add_argument("--operators", nargs="+", default=list(OPERATORS), choices=OPERATORS)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--table", action="store_true", help="only print the table and remake the figure from runs/")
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
