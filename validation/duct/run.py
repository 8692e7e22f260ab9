"""Start-up of laminar flow in a square duct (3D walls) against its series solution, at
H/dx = 10, 20, 30, for the schemes.

Usage (from the repository root, after `pip install -e .`):

    python validation/duct/run.py                        # ql_delta_les and delta_sph
    python validation/duct/run.py --schemes sps --res 10 20
    python validation/duct/run.py --operators morris --threads 1

Measured: the L_inf error max_f |u_f - u(y_f, z_f, t)| / U over the fluid particles at
t = 0.02, 0.05, 0.1, 0.2 H^2/nu (the last within 2 % of the steady state), its maximum over
those times, the cross-flow max_f |(v, w)| / U, and the convergence order between resolutions,
for each viscous operator asked (``viscous_operator``, docs/physics.md §2.7).
Writes results.md, duct.png (profiles on the mid-plane z = H/2 and the error against H/dx) and
data/*.csv next to this script (results_morris.md, duct_morris.png for ``--operators morris``).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
TIMES = (0.02, 0.05, 0.1, 0.2)            # units of H^2 / nu


OPERATORS = ("monaghan_gingold", "morris")


def run(scheme: str, H_dx: int, operator: str = OPERATORS[0], threads: int = 0) -> dict:
    from lesph.cases import duct
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation
    from lesph.schemes import operator_settings
    ops = operator_settings(scheme, operator)
    sim = Simulation(resolve({"case": "duct", "scheme": scheme, "duct": {"H_dx": H_dx},
                              scheme: ops, "numerics": {"threads": threads},
                              "time": {"t_end": TIMES[-1]}, "output": {"snapshot_every": 0.0}}))
    sim.initialise()
    cp = sim.case_params
    scale, U = cp["H"] ** 2 / cp["nu"], duct.centreline_speed(cp)
    t0 = time.perf_counter()
    name = scheme if operator == OPERATORS[0] else f"{scheme}+{operator}"
    out = {"scheme": name, "H_dx": H_dx, "err": [], "cross": []}
    for T in TIMES:
        while sim.t < T * scale * (1 - 1e-12):
            sim.step()
        st = sim.state
        fl = st.kind == 0
        ex = duct.exact(cp, st.x[1, fl], st.x[2, fl], sim.t)
        out["err"].append(float(np.abs(st.u[0, fl] - ex).max()) / U)
        out["cross"].append(float(np.abs(st.u[1:, fl]).max()) / U)
    mid = fl & (np.abs(st.x[2] - 0.5 * cp["H"]) < 0.6 * sim.setup.dx)
    y = st.x[1, mid]
    k = np.argsort(y)
    DATA.mkdir(exist_ok=True)
    np.savetxt(DATA / f"{name}_{H_dx}.csv",
               np.c_[y[k] / cp["H"], st.u[0, mid][k] / U,
                     duct.exact(cp, y[k], np.full(k.size, 0.5 * cp["H"]), sim.t) / U],
               delimiter=",", header="y_over_H,u_over_U,exact_over_U", comments="")
    out.update(steps=sim.step_count, wall=time.perf_counter() - t0,
               n=int(st.x.shape[1]), n_fluid=int(fl.sum()))
    print(out, flush=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--schemes", nargs="+", default=["ql_delta_les", "delta_sph"])
    ap.add_argument("--res", nargs="+", type=int, default=[10, 20, 30])
    ap.add_argument("--operators", nargs="+", choices=OPERATORS, default=[OPERATORS[0]],
                    help="viscous operators (default: the seed's)")
    ap.add_argument("--threads", type=int, default=0, help="threads (default: all)")
    a = ap.parse_args()
    rows = [run(s, r, o, a.threads) for o in a.operators for s in a.schemes for r in a.res]
    L = ["# Square duct (3D walls) against the series solution", "",
         f"Made by `python validation/duct/run.py{' '.join([''] + sys.argv[1:])}` (2 shared "
         "cores; +morris: `viscous_operator = \"morris\"`, and `eddy_operator` for the LES "
         "schemes).  L_inf error "
         "max_f |u_f - u(y_f, z_f, t)| / U (U = 0.07367 F H^2/nu, the steady centreline speed) "
         "at t = " + ", ".join(f"{t:g}" for t in TIMES) + " H^2/nu, its maximum over those "
         "times, the cross-flow max |(v, w)| / U at the end, the order of the maximum between "
         "successive resolutions.", "",
         "| scheme | H/dx | particles | " + " | ".join(f"t = {t:g}" for t in TIMES)
         + " | max | cross-flow | order | steps | wall (s) |",
         "|---" * (8 + len(TIMES)) + "|"]
    prev = {}
    for r in rows:
        worst = max(r["err"])
        p = prev.get(r["scheme"])
        order = f"{math.log(p[1] / worst) / math.log(r['H_dx'] / p[0]):.2f}" if p else ""
        prev[r["scheme"]] = (r["H_dx"], worst)
        L.append(f"| {r['scheme']} | {r['H_dx']} | {r['n']} | "
                 + " | ".join(f"{e:.2e}" for e in r["err"])
                 + f" | {worst:.2e} | {r['cross'][-1]:.1e} | {order} | {r['steps']} | "
                 f"{r['wall']:.0f} |")
    # the seed's operator's table is results.md; one of other operators only gets its own
    tag = "" if OPERATORS[0] in a.operators else "_" + "_".join(a.operators)
    L += ["", f"![duct](duct{tag}.png)", ""]
    (HERE / f"results{tag}.md").write_text("\n".join(L))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for r in [r for r in rows if r["H_dx"] == max(a.res)]:
        d = np.loadtxt(DATA / f"{r['scheme']}_{r['H_dx']}.csv", delimiter=",", skiprows=1)
        ax[0].plot(d[:, 0], d[:, 1], ".", ms=3, label=f"{r['scheme']}, H/dx = {r['H_dx']}")
    ax[0].plot(d[:, 0], d[:, 2], "k-", lw=1, label="series")
    ax[0].set(xlabel="y / H", ylabel="u / U", title=f"mid-plane z = H/2, t = {TIMES[-1]} H^2/nu")
    ax[0].legend(fontsize=7)
    for s in dict.fromkeys(r["scheme"] for r in rows):
        rs = [r for r in rows if r["scheme"] == s]
        ax[1].loglog([r["H_dx"] for r in rs], [max(r["err"]) for r in rs], "o-", label=s)
    ax[1].set(xlabel="H / dx", ylabel="max over t of L_inf / U")
    ax[1].legend(fontsize=7)
    ax[1].grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(HERE / f"duct{tag}.png", dpi=120)
    print("\n".join(L))


if __name__ == "__main__":
    main()
