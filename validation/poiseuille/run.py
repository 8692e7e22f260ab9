"""Start-up of plane Poiseuille flow against the series of Morris, Fox & Zhu 1997, every
scheme, H/dx = 20, 40, 80: the L_inf error of u(y, t) and its convergence order.

Usage (from the repository root, after `pip install -e .`):

    python validation/poiseuille/run.py                       # every scheme, H/dx 20 40 80
    python validation/poiseuille/run.py --scheme delta_sph --res 20 40
    python validation/poiseuille/run.py --operator morris     # the Morris viscous operator
    python validation/poiseuille/run.py --table               # results.md and the figure from data/

The error at time t is max_f |u_x,f - u(y_f, t)| / U over the fluid particles (U = F H^2/(8 nu),
the steady centreline speed), sampled every 0.02 H^2/nu to t = 0.4 H^2/nu; the table gives it
at the end and its maximum over the samples, and the order log2(e(H/dx) / e(2 H/dx)).
``--operator morris`` sets the schemes' ``viscous_operator`` (and the LES schemes'
``eddy_operator``) to Morris's operator (docs/physics.md §2.7); its files are named
<scheme>+morris.  Writes data/<scheme>_<res>.csv (t, L_inf, and the final profile in profile_<scheme>_<res>.csv),
results.md and poiseuille.png next to this script.  About 12 min on 2 cores for all runs.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
SCHEMES = ("ql_delta_les", "delta_les", "delta_sph", "sps")
T_END, EVERY = 0.4, 0.02          # units of H^2 / nu


def variant(scheme: str, operator: str | None) -> str:
    return scheme if operator is None else f"{scheme}+{operator}"


def run(scheme: str, res: int, operator: str | None = None, threads: int = 0) -> dict:
    from lesph.callbacks import Callback
    from lesph.cases import poiseuille
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation
    case = {"H_dx": res}
    raw = {"case": "poiseuille", "scheme": scheme, "poiseuille": case,
           "numerics": {"threads": threads}}
    if operator is not None:
        from lesph.schemes import operator_settings
        raw[scheme] = operator_settings(scheme, operator)
    params = resolve(raw)
    name = variant(scheme, operator)
    cp = params["poiseuille"]
    T = cp["H"] ** 2 / cp["nu"]
    params["time"]["t_end"] = T_END * T
    sim = Simulation(params)
    sim.initialise()
    U = poiseuille.centreline_speed(cp)
    rows = []

    def sample(sim):
        st = sim.state
        fl = st.kind == 0
        e = np.abs(st.u[0, fl] - poiseuille.exact(cp, st.x[1, fl], sim.t)) / U
        rows.append((sim.t / T, float(e.max())))
    t0 = time.perf_counter()
    sim.run(progress=False, callbacks=[Callback(sample, every_t=EVERY * T)])
    wall = time.perf_counter() - t0
    st = sim.state
    fl = st.kind == 0
    DATA.mkdir(exist_ok=True)
    np.savetxt(DATA / f"{name}_{res}.csv", np.array(rows), delimiter=",",
               header="t_over_H2_nu,L_inf_over_U", comments="")
    prof = np.vstack([st.x[1, fl] / cp["H"], st.u[0, fl] / U]).T
    np.savetxt(DATA / f"profile_{name}_{res}.csv", prof[np.argsort(prof[:, 0])],
               delimiter=",", header="y_over_H,u_over_U", comments="", fmt="%.6e")
    print(f"{name:20s} H/dx = {res:3d}: L_inf/U at the end {rows[-1][1]:.3e}, max over t "
          f"{max(r[1] for r in rows):.3e}; {sim.step_count} steps, {wall:.0f} s", flush=True)
    with open(DATA / "wall_seconds.csv", "a") as f:
        f.write(f"{name},{res},{sim.step_count},{wall:.1f}\n")
    return {"rows": rows, "wall": wall}


def table() -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from lesph.callbacks import Callback
    from lesph.cases import poiseuille
    from lesph.runconfig import resolve
    res_all = sorted({int(p.stem.rsplit("_", 1)[1]) for p in DATA.glob("*_*.csv")
                      if not p.stem.startswith(("profile", "wall"))})
    lines = ["# Poiseuille start-up against Morris et al. 1997 (series solution)", "",
             "Command: `python validation/poiseuille/run.py` (then `--table`).  L_inf/U = "
             "max over fluid particles of |u_x - u_exact(y, t)| / U, U = F H^2/(8 nu); "
             f"samples every {EVERY} H^2/nu to t = {T_END} H^2/nu.  Order: log2 of the ratio "
             "at successive resolutions (end / max over t).", "",
             "| scheme | H/dx | L_inf/U at the end | max over t | order (end) | order (max) |",
             "|---|---|---|---|---|---|"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for s in [variant(s, o) for o in (None, "morris") for s in SCHEMES]:
        prev = None
        for r in res_all:
            f = DATA / f"{s}_{r}.csv"
            if not f.exists():
                continue
            d = np.loadtxt(f, delimiter=",", skiprows=1, ndmin=2)
            end, mx = d[-1, 1], d[:, 1].max()
            o = ("", "") if prev is None or prev[0] != r // 2 else (
                f"{np.log2(prev[1] / end):.2f}", f"{np.log2(prev[2] / mx):.2f}")
            lines.append(f"| {s} | {r} | {end:.3e} | {mx:.3e} | {o[0]} | {o[1]} |")
            prev = (r, end, mx)
            if r == res_all[-1]:
                a1.semilogy(d[:, 0], d[:, 1], label=f"{s}, H/dx = {r}")
                p = np.loadtxt(DATA / f"profile_{s}_{r}.csv", delimiter=",", skiprows=1)
                a2.plot(p[:, 1], p[:, 0], ".", ms=2, label=f"{s}, H/dx = {r}")
    cp = resolve({"case": "poiseuille"})["poiseuille"]
    y = np.linspace(0, 1, 201)
    a2.plot(poiseuille.exact(cp, y * cp["H"], T_END * cp["H"] ** 2 / cp["nu"])
            / poiseuille.centreline_speed(cp), y, "k-", lw=1, label="series")
    a1.set(xlabel="t nu / H^2", ylabel="L_inf / U", title="error against the series")
    a2.set(xlabel="u / U", ylabel="y / H", title=f"profile at t = {T_END} H^2/nu")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "poiseuille.png", dpi=120)
    lines += ["", "Reading: with each scheme's own operator (the first twelve rows) the error does "
              "not fall with H/dx.  On the lattice start the Monaghan-Gingold viscous term with "
              "h = 2 dx carries 0.959 of the exact shear stress of a lattice-aligned shear flow "
              "(a lattice sum, independent of dx: tests/physics/test_viscous_lattice.py, "
              "docs/physics.md §2.7), so the flow runs towards a steady state about 4 % fast at "
              "every resolution; the three delta-SPH-family schemes share that term and show "
              "the same numbers (at Re = 0.0125 their LES and shifting terms are negligible).  "
              "sps has the Lo-Shao laminar term instead (a Morris form with eta^2 = 0.01 h^2), "
              "whose lattice error is smaller: 1.7 % to 1.4 %, falling slowly.", "",
              "With Morris's operator (`viscous_operator = \"morris\"`, and `eddy_operator` "
              "for the LES schemes; sps: its Lo-Shao term with eta = 0; the +morris rows) the "
              "lattice bias is 0.9992 and the error converges: 1.17 %, 0.40 %, 0.16 % at "
              "H/dx = 20, 40, 80 (order 1.5, 1.4), the same to three digits for all four "
              "schemes, and largest at the end of every run (the error grows as the flow "
              "approaches its steady state)."]
    wall = DATA / "wall_seconds.csv"
    if wall.exists():
        lines += ["", "Wall time (2 cores, shared with other jobs; the first run of a scheme "
                  "includes compiling its kernels): scheme, H/dx, steps, seconds", "",
                  "```", wall.read_text().strip(), "```"]
    (HERE / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", nargs="+", default=list(SCHEMES))
    ap.add_argument("--res", type=int, nargs="+", default=[20, 40, 80])
    ap.add_argument("--operator", choices=("morris",), default=None,
                    help="the viscous operator (default: each scheme's own)")
    ap.add_argument("--threads", type=int, default=0, help="threads (default: all)")
    ap.add_argument("--table", action="store_true")
    a = ap.parse_args()
    if not a.table:
        for s in a.scheme:
            for r in a.res:
                run(s, r, a.operator, a.threads)
    table()


if __name__ == "__main__":
    main()
