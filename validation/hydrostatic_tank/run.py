"""Still water in a tank (H/dx = 40, 1 000 steps) with every scheme: the pressure against
rho0 g (H - y) and how far the particles stay at rest.

Usage (from the repository root, after `pip install -e .`):

    python validation/hydrostatic_tank/run.py                  # every scheme, both starts
    python validation/hydrostatic_tank/run.py --scheme delta_sph --settle 500
    python validation/hydrostatic_tank/run.py --scheme ql_delta_les --shift-scale 1 0.1

Two starts: the lattice with the continuous hydrostatic density (--settle 0), and the same
settled first by 500 steps of kinetic damping (the case's settle_steps, lesph.settle), after
which the clock starts at 0.  Measured at the end (step 1 000) and over the run: max_f |u_f| /
sqrt(g H); the pressure error
|p - rho0 g (H - y)| / (rho0 g H) as the worst particle, the worst particle of the bulk (3 dx from
the surface and the walls) and the row means of the centre column |x - W/2| < 2 dx; the closure
residual of the energy budget.  Writes data/<scheme>_settle<N>.csv (t, max|u|/sqrt(gH)),
data/profile_<scheme>_settle<N>.csv, results.md and tank.png (pressure profiles and speeds) next
to this script.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
SCHEMES = ("ql_delta_les", "delta_les", "delta_sph", "sps")
STEPS = 1000


def run(scheme: str, H_dx: int, settle: int, shift_scale: float = 1.0) -> dict:
    from lesph.callbacks import Callback
    from lesph.cases import hydrostatic_tank as ht
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation
    over = {scheme: {"shift_scale": shift_scale}} if shift_scale != 1.0 else {}
    params = resolve({"case": "hydrostatic_tank", "scheme": scheme, **over,
                      "hydrostatic_tank": {"H_dx": H_dx, "settle_steps": settle},
                      "time": {"max_steps": STEPS}, "output": {"snapshot_every": 0.0}})
    sim = Simulation(params)
    t0 = time.perf_counter()
    sim.initialise()
    settle_wall = time.perf_counter() - t0
    t0 = time.perf_counter()
    speeds = []

    def sample(sim):
        st = sim.state
        fl = st.kind == 0
        speeds.append((sim.t, float(np.linalg.norm(st.u[:, fl], axis=0).max()) / sim.setup.U))
    sim.run(progress=False, callbacks=[Callback(sample, every_steps=1)])
    wall = time.perf_counter() - t0
    st, cp, dx = sim.state, params["hydrostatic_tank"], sim.setup.dx
    fl = st.kind == 0
    p = sim.scheme.fields(st.x, st.u, st.rho, st.m, sim.nlist, st.kind, N=st.N, body=st.body)["p"]
    p_H, _ = ht.hydrostatic(cp, sim.setup, st.x[1])
    scale = cp["rho0"] * cp["g"] * cp["H"]
    err = np.abs(p - p_H) / scale
    W = ht.geometry(cp)["W"]
    bulk = fl & (st.x[1] > 3 * dx) & (st.x[1] < cp["H"] - 3 * dx) & (st.x[0] > 3 * dx) & (
        st.x[0] < W - 3 * dx)
    col = fl & (np.abs(st.x[0] - W / 2) < 2 * dx)
    rows = np.round(st.x[1, col] / dx - 0.5).astype(int)
    prof = np.array([(st.x[1, col][rows == k].mean() / cp["H"], p[col][rows == k].mean() / scale)
                     for k in np.unique(rows)])
    col_err = np.abs(prof[:, 1] - (1 - prof[:, 0])).max()
    row = dict(zip(sim.series_columns(), sim.series[-1]))
    Qsum = sum(abs(v) for k, v in row.items() if k.startswith("Q_"))
    DATA.mkdir(exist_ok=True)
    tag = f"{scheme}_settle{settle}" + (f"_f{shift_scale:g}" if over else "")
    np.savetxt(DATA / f"{tag}.csv", np.array(speeds), delimiter=",",
               header="t,max_u_over_sqrt_gH", comments="")
    np.savetxt(DATA / f"profile_{tag}.csv", prof, delimiter=",",
               header="y_over_H,p_over_rho0_g_H", comments="")
    s = np.array(speeds)
    label = scheme + (f" (shift_scale {shift_scale:g})" if over else "")
    out = {"scheme": label, "name": scheme, "shift_scale": shift_scale, "settle": settle,
           "tag": tag, "settle_wall": settle_wall,
           "steps": sim.step_count, "t": sim.t, "u_end": s[-1, 1],
           "u_max": s[:, 1].max(), "t_umax": s[np.argmax(s[:, 1]), 0], "p_worst": err[fl].max(),
           "p_bulk": err[bulk].max(), "p_col": col_err, "res": row["E_residual"] / Qsum,
           "wall": wall}
    print(out, flush=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", nargs="+", default=list(SCHEMES))
    ap.add_argument("--H-dx", type=int, default=40)
    ap.add_argument("--settle", type=int, nargs="+", default=[0, 500],
                    help="settling steps before t = 0 (0: the lattice start)")
    ap.add_argument("--shift-scale", type=float, nargs="+", default=[1.0, 0.1],
                    help="ql_delta_les's shift_scale values (each a run of its own)")
    a = ap.parse_args()
    res = [run(s, a.H_dx, n, f) for n in a.settle for s in a.scheme
           for f in (a.shift_scale if s == "ql_delta_les" else [1.0])]
    lines = ["# Still tank (hydrostatic), H/dx = %d, %d steps" % (a.H_dx, STEPS), "",
             "Command: `python validation/hydrostatic_tank/run.py`.  Speeds in units of sqrt(g H); "
             "pressure errors in units of rho0 g H; `column`: the largest error of the row means "
             "of the centre column; `bulk`: the worst particle 3 dx from the surface and walls; "
             "`worst`: the worst fluid particle anywhere (a bottom corner); residual: "
             "E_residual / sum |Q|; `settle`: steps of kinetic damping before t = 0 (0: the "
             "lattice start), and their wall time; `shift_scale`: ql_delta_les's shifting "
             "speed as a fraction of U = sqrt(g H) (1: the seed's law).", "",
             "| scheme | settle (wall s) | steps | t (s) | max\\|u\\| end | max\\|u\\| over run (at t) "
             "| p column | p bulk | p worst | budget residual | wall s |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in res:
        lines.append(f"| {r['scheme']} | {r['settle']} ({r['settle_wall']:.0f}) | {r['steps']} "
                     f"| {r['t']:.3f} | {r['u_end']:.2e} | "
                     f"{r['u_max']:.2e} ({r['t_umax']:.3f}) | {r['p_col']:.2%} | "
                     f"{r['p_bulk']:.2%} | {r['p_worst']:.2%} | {r['res']:.1e} | {r['wall']:.0f} |")
    (HERE / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for r in res:
        k = a.scheme.index(r["name"]) + (len(a.scheme) if r["shift_scale"] != 1.0 else 0)
        style = dict(ls="-" if r["settle"] else ":", color=f"C{k}")
        name = f"{r['scheme']}, " + (f"settled {r['settle']}" if r["settle"] else "lattice")
        p = np.loadtxt(DATA / f"profile_{r['tag']}.csv", delimiter=",", skiprows=1)
        a1.plot(p[:, 1] - (1 - p[:, 0]), p[:, 0], marker=".", ms=3, label=name, **style)
        d = np.loadtxt(DATA / f"{r['tag']}.csv", delimiter=",", skiprows=1)
        a2.semilogy(d[:, 0], d[:, 1], label=name, **style)
    a1.set(xlabel="(p - rho0 g (H - y)) / (rho0 g H), centre column", ylabel="y / H")
    a2.axhline(1e-3, color="k", lw=0.5)
    a2.set(xlabel="t (s)", ylabel="max |u| / sqrt(g H)")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "tank.png", dpi=120)


if __name__ == "__main__":
    main()
