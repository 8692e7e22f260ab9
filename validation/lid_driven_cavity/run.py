"""Lid-driven cavity against Ghia, Ghia & Shin 1982: centreline u(y) and v(x) of the steady flow.

Usage (from the repository root, after `pip install -e .`):

    python validation/lid_driven_cavity/run.py --scheme delta_sph+shifting --Re 100 --res 100
    python validation/lid_driven_cavity/run.py --table        # results.md and cavity.png from data/

On a GPU (`--backend cuda`, with `--budget-s` for a call of bounded length and `--data DIR`
for its output): `bash validation/lid_driven_cavity/gpu.sh` runs the L/dx = 200 set; copy its
data/ files here and make the table with `--table`.

A CPU run too long for one sitting (L/dx = 200) runs as `lesph run lid_driven_cavity --set
scheme=S --set lid_driven_cavity.L_dx=200 --set lid_driven_cavity.Re=RE --out RUN_DIR` (and
`--set delta_sph.shifting=true` for delta_sph), which
`lesph run --restart RUN_DIR` continues bitwise after a stop; `--from-run RUN_DIR` then reads
its snapshots (one per L/U) into the same data/ files (and the thread count the table prints
beside the wall time from its numerics.threads: set it, `--set numerics.threads=2`).  A run
started from a coarser run's steady state (`lesph run lid_driven_cavity ... --init-from
COARSE_RUN_DIR --set time.t_end=T`, docs/numerics.md) continues that run's clock; its row
names the source beside the wall time, whose seconds it does not include (and the source's own
source, for a chain of such starts, while the sources' directories are there).

Each run goes to tU/L = --t-end (by default 20 at Re = 100, 30 otherwise) and records, every
1 L/U, the RMS and maximum deviation (in units of U) of u on x = L/2 and v on y = L/2 from
Ghia's table at its 15 interior points (Shepard interpolation of the fluid particles with the SPH kernel:
lesph.cases.lid_driven_cavity.centreline), so the table shows how steady the flow is.  Since
Ghia's table is itself a few 0.001 U off the converged solution, the last snapshot is also
measured against accurate ones: the centrelines' extrema against Marchi, Suero & Araki 2009
(Re = 100) and Botella & Peyret 1998 (Re = 1000), and at Re = 1000 the centrelines at Ghia's
points against Botella & Peyret's spectral values there.  Writes
data/<scheme>_Re<Re>_<res>.csv (history), data/profiles_<scheme>_Re<Re>_<res>.csv (final
centreline values at Ghia's points), data/extrema_<scheme>_Re<Re>_<res>.csv (their final
extrema), results.md (the three tables) and cavity.png (the centrelines, and their deviations
from the most accurate solution at Ghia's points) next to this script.  Measured wall time on 2
shared cores: ql_delta_les at L/dx = 50, Re = 100, to tU/L = 20 (15 991 steps), 40 min; its
nu^delta limit at the lid's corners is about 4 times below the acoustic one, so L/dx = 100 takes
about 8 times as long.  The Lagrangian schemes lose particles at the lid's corners
(docs/physics.md §11.5); ``--scheme delta_sph+shifting`` is delta_sph with its particle
shifting on (``delta_sph.shifting = true``, docs/physics.md §4.1), whose acoustic step at
L/dx = 100 is a quarter of ql_delta_les's (7 340 steps to tU/L = 20; at Re = 1000, to
tU/L = 30, 11 010 steps, about an hour on one shared thread).
"""

from __future__ import annotations

import argparse
import math
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"


def scheme_params(spec: str) -> dict:
    """The parameters of a scheme spec: a scheme's name, or name+flag for one of its boolean
    parameters on (``delta_sph+shifting``)."""
    name, *flags = spec.split("+")
    return {"scheme": name, name: {f: True for f in flags}}


def tag_of(params: dict) -> str:
    """The spec of a run's scheme (:func:`scheme_params` inverted) for its file names."""
    name = params["scheme"]
    return "+".join([name] + [f for f in ("shifting",) if params[name].get(f) is True])


def run(scheme: str, Re: float, res: int, t_end: float, backend: str = "cpu",
        deadline: float = math.inf, data: Path = DATA) -> str:
    """One run to tU/L = t_end on ``backend``, its history written to ``data`` at every L/U;
    stopped at the first step that ends after ``deadline`` (time.perf_counter()) or at a
    blow-up (said in one line), keeping the history to the last whole L/U.  Returns "done"
    (t_end reached), "out of time" or "blew up"."""
    from lesph.cases import lid_driven_cavity as cav
    from lesph.runconfig import resolve
    from lesph.simulation import BlowUp, Simulation
    params = resolve({"case": "lid_driven_cavity", **scheme_params(scheme),
                      "lid_driven_cavity": {"Re": Re, "L_dx": res}, "time": {"t_end": t_end},
                      "numerics": {"backend": backend}, "output": {"snapshot_every": 1.0}})
    tag = f"{tag_of(params)}_Re{int(Re)}_{res}"
    if time.perf_counter() > deadline:
        print(f"{tag}: not started, out of time", flush=True)
        return "out of time"
    cp = params["lid_driven_cavity"]
    T = cp["L"] / cp["U"]
    sim = Simulation(params)
    sim.initialise()
    be = sim.backend
    rows, t0, last = [], time.perf_counter(), None

    def finish(outcome: str) -> str:
        # the extrema of the last whole L/U's centrelines: about 2 s at L/dx = 200, once per
        # run rather than per L/U (a GPU call's budget)
        if last is not None:
            write_extrema(data, tag, cav.centreline_extrema(cp, *last, sim.setup.h))
        return outcome

    while sim.t < t_end * T * (1 - 1e-12):
        if time.perf_counter() > deadline:
            print(f"{tag}: out of time at tU/L = {sim.t / T:.2f}, step {sim.step_count}; "
                  f"the history ends at the last whole L/U", flush=True)
            return finish("out of time")
        try:
            sim.step()
        except BlowUp as e:
            print(f"{tag}: {e}; the history ends at the last whole L/U", flush=True)
            return finish("blew up")
        if sim.snapshots.next <= sim.t * (1 + 1e-12):       # landed on a whole tU/L
            sim.snapshots.advance(sim.t)
            st = sim.state
            # host copies (the backend's device arrays on the GPU)
            x, u, kind = be.to_host(st.x), be.to_host(st.u), be.to_host(st.kind)
            V = be.to_host(st.m) / be.to_host(st.rho)
            fl = kind == 0
            e = cav.ghia_errors(cp, x[:, fl], u[:, fl], V[fl], sim.setup.h)
            rows.append((sim.t / T, sim.step_count, e["rms_u"], e["max_u"], e["rms_v"],
                         e["max_v"], time.perf_counter() - t0,
                         depth_outside(x[:, fl], cp, sim.setup.dx)))
            last = (x[:, fl], u[:, fl], V[fl])
            print(f"{tag}: tU/L = {sim.t / T:5.1f}, step {sim.step_count}, u rms/max "
                  f"{e['rms_u']:.4f}/{e['max_u']:.4f}, v rms/max {e['rms_v']:.4f}/"
                  f"{e['max_v']:.4f}, {rows[-1][6]:.0f} s, outside {rows[-1][7]:.2f} dx "
                  f"({sim.dt_limit})", flush=True)
            # written at every L/U, so a run stopped early keeps what it measured
            write(tag, rows, e, data)
            if len(rows) == 1:
                write_where(data, tag, be)
    return finish("done")


def depth_outside(x, params: dict, dx: float) -> float:
    """The deepest a fluid particle lies outside the cavity [0, L]^2, in units of dx (0 when
    every particle is inside; more than 1/2: it has crossed a wall's face by more than half a
    spacing)."""
    L = params["L"]
    return float(np.maximum(np.maximum(-x, x - L), 0.0).max() / dx)


def write(tag: str, rows: list, e: dict, data: Path = DATA) -> None:
    """data/<tag>.csv (the history) and data/profiles_<tag>.csv (the last centrelines at
    Ghia's points)."""
    data.mkdir(parents=True, exist_ok=True)
    np.savetxt(data / f"{tag}.csv", np.array(rows), delimiter=",",
               header="tU_L,step,rms_u,max_u,rms_v,max_v,wall_s,depth_dx", comments="")
    np.savetxt(data / f"profiles_{tag}.csv", np.vstack([e["u"], e["v"]]).T,
               delimiter=",", header="u_over_U_at_ghia_y,v_over_U_at_ghia_x", comments="")


def write_extrema(data: Path, tag: str, ext: dict) -> None:
    """data/extrema_<tag>.csv: the centrelines' extrema
    (lesph.cases.lid_driven_cavity.centreline_extrema) as (value / U, where / L)."""
    data.mkdir(parents=True, exist_ok=True)
    (data / f"extrema_{tag}.csv").write_text(
        "quantity,value_over_U,where_over_L\n"
        + "".join(f"{k},{v!r},{w!r}\n" for k, (v, w) in ext.items()))


def read_extrema(path: Path) -> dict:
    """A data/extrema_<tag>.csv as :func:`write_extrema` wrote it:
    {quantity: (value / U, where / L)}."""
    rows = [line.split(",") for line in path.read_text().splitlines()[1:]]
    return {k: (float(v), float(w)) for k, v, w in rows}


# where the runs without a where_<tag>.txt (those before it) were timed
ONE_THREAD = "CPU, 1 thread"


def on_cpu(threads: int) -> str:
    """The table's name of a CPU run on ``threads`` threads."""
    return f"CPU, {threads} thread{'s' if threads > 1 else ''}"


def write_where(data: Path, tag: str, backend=None, where: str | None = None) -> None:
    """data/where_<tag>.txt: the machine a run's wall time was measured on (a GPU's name; for
    the CPU, the thread count), which the table prints beside it; from ``backend``, or said as
    ``where``.  No file: this 2-core machine, one thread (:data:`ONE_THREAD`)."""
    if where is None:
        from lesph.backends import require
        where = require(backend.name) or on_cpu(backend.threads)
    data.mkdir(parents=True, exist_ok=True)
    (data / f"where_{tag}.txt").write_text(where + "\n")


def from_run(run_dir: Path, data: Path = DATA) -> None:
    """The same history from the snapshots of a `lesph run lid_driven_cavity` run directory
    (one per L/U by the case's default), for runs too long for one sitting: `lesph run
    --restart` continues them bitwise.  The wall time is the run's own (timeseries.csv)."""
    from lesph.cases import CASES
    from lesph.cases import lid_driven_cavity as cav
    from lesph.config import load_toml
    from lesph.io import read_csv, read_vtp
    from lesph.runconfig import resolve
    params = resolve(load_toml(run_dir / "params.toml"))
    if params["case"] != "lid_driven_cavity":
        raise SystemExit(f"{run_dir}: a {params['case']} run, not lid_driven_cavity")
    cp = params["lid_driven_cavity"]
    h = CASES["lid_driven_cavity"].setup(cp).h
    T = cp["L"] / cp["U"]
    cols, series = read_csv(run_dir / "timeseries.csv")
    ts = np.array([[r[cols.index(c)] for c in ("t", "step", "wall_s")] for r in series],
                  dtype=float)
    rows, e, last = [], None, None
    for ds in ET.parse(run_dir / "particles.pvd").getroot().iter("DataSet"):
        t = float(ds.get("timestep"))
        if t <= 0.0:
            continue
        x, d = read_vtp(run_dir / ds.get("file"))
        fl = d["kind"] == 0
        e = cav.ghia_errors(cp, x[:2, fl], d["velocity"][:2, fl], d["V"][fl], h)
        last = (x[:2, fl], d["velocity"][:2, fl], d["V"][fl])
        k = min(np.searchsorted(ts[:, 0], t * (1 - 1e-12)), len(ts) - 1)  # the row at t or after
        rows.append((t / T, ts[k, 1], e["rms_u"], e["max_u"], e["rms_v"], e["max_v"], ts[k, 2],
                     depth_outside(x[:2, fl], cp, cp["L"] / cp["L_dx"])))
        print(f"{run_dir.name}: tU/L = {t / T:5.1f}, u rms/max {e['rms_u']:.4f}/"
              f"{e['max_u']:.4f}, v rms/max {e['rms_v']:.4f}/{e['max_v']:.4f}")
    if e is None:
        raise SystemExit(f"{run_dir}: no snapshot after t = 0 yet")
    tag = f"{tag_of(params)}_Re{int(cp['Re'])}_{cp['L_dx']}"
    write(tag, rows, e, data)
    write_extrema(data, tag, cav.centreline_extrema(cp, *last, h))
    # params.toml holds the thread count as set (0: all cores; a restart may change it, and
    # the last one's is kept), and not a GPU's name
    num = params["numerics"]
    where = (f"{num['backend']} (device not recorded)" if num["backend"] != "cpu" else
             on_cpu(num["threads"]) if num["threads"] else "CPU, all cores")
    write_where(data, tag, where=where + started_from(run_dir, T))


def started_from(run_dir: Path, T: float) -> str:
    """For a run started with `lesph run --init-from` (its initial_state.toml): where it
    started, and the source's wall seconds, which its own do not include; else ''.  A source
    that was itself started from another run (its initial_state.toml, while its directory is
    still there) is followed back, and the chain's seconds are listed, nearest first."""
    import tomllib
    from lesph.init_from import RECORD
    starts, walls = [], []
    rec = run_dir / RECORD
    while rec.is_file():
        r = tomllib.loads(rec.read_text())
        s = r["source"]
        starts.append(f"L/dx = {r['source_case']['L_dx']} at tU/L = {s['t'] / T:g}")
        walls.append(f"{s['wall_s']:.0f}")
        rec = Path(s["run_dir"]) / RECORD
    if not starts:
        return ""
    return (f"; from {', itself from '.join(starts)} (--init-from), whose "
            f"{' + '.join(walls)} s are not included")


def run_order(tag: str) -> tuple:
    """The tables' order of a run's tag <scheme>_Re<Re>_<L/dx>: by scheme, then Re and L/dx
    as numbers."""
    scheme, rest = tag.split("_Re")
    Re, res = (int(v) for v in rest.split("_"))
    return scheme, Re, res


def table() -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from lesph.cases import lid_driven_cavity as cav
    runs = sorted((p.stem for p in DATA.glob("*_Re*_*.csv")
                   if not p.stem.startswith(("profiles", "extrema"))), key=run_order)
    lines = ["# Lid-driven cavity against Ghia, Ghia & Shin 1982", "",
             "Command: `python validation/lid_driven_cavity/run.py --scheme S --Re RE --res N`, "
             "then `--table` (L/dx = 200: `--from-run RUN_DIR`, or on a GPU `gpu.sh`; see the "
             "script).  Deviations from Ghia's Tables I (u on x = L/2) and II (v on y = L/2) at "
             "their 15 interior points, in units of the lid speed U, at the end of the run; "
             "`change` is the largest change of the four numbers over the last 5 L/U (how steady "
             "the flow is); `outside`: the deepest any fluid particle lay outside the cavity, in "
             "units of dx, at the snapshots (every L/U).  Wall time: one thread of this 2-core "
             "machine, shared with other jobs, unless a device is named beside it.  "
             "`delta_sph+shifting`: delta_sph with `delta_sph.shifting = true` "
             "(docs/physics.md §4.1); without it delta_sph loses a particle into the lid at "
             "Re = 1000 (L/dx = 100, tU/L = 0.53).  Every row is run with the walls' tangential "
             "velocity in the continuity term of docs/physics.md §11.1 (the fluid's mean along "
             "the lid, 0 on the resting walls).", "",
             "| scheme | Re | L/dx | tU/L | u RMS | u max | v RMS | v max | change (last 5 L/U) "
             "| steps | wall s | outside (dx) |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    Res = sorted({int(r.split("_Re")[1].split("_")[0]) for r in runs})
    # row 0 the centrelines; rows 1 and 2 the deviations of u and v at Ghia's points from the
    # most accurate solution there (Botella & Peyret at Re = 1 000, Ghia at Re = 100)
    fig, axes = plt.subplots(3, max(1, len(Res)), figsize=(5 * max(1, len(Res)), 12),
                             squeeze=False)

    def best(Re):
        return ((cav.BOTELLA_U[Re], cav.BOTELLA_V[Re], "Botella & Peyret")
                if Re in cav.BOTELLA_U else (cav.GHIA_U[Re], cav.GHIA_V[Re], "Ghia"))
    for r in runs:
        d = np.loadtxt(DATA / f"{r}.csv", delimiter=",", skiprows=1, ndmin=2)
        scheme, rest = r.split("_Re")
        Re, res = (int(v) for v in rest.split("_"))
        last = d[-1]
        old = d[max(0, len(d) - 6)]
        change = np.abs(last[2:6] - old[2:6]).max()
        depth = f"{d[:, 7].max():.2f}"  # the deepest excursion over the run
        wf = DATA / f"where_{r}.txt"
        where = wf.read_text().strip() if wf.exists() else ONE_THREAD
        wall = f"{last[6]:.0f}" + ("" if where == ONE_THREAD else f" ({where})")
        lines.append(f"| {scheme} | {Re} | {res} | {last[0]:.0f} | {last[2]:.4f} | {last[3]:.4f} "
                     f"| {last[4]:.4f} | {last[5]:.4f} | {change:.4f} | {int(last[1])} | "
                     f"{wall} | {depth} |")
        p = np.loadtxt(DATA / f"profiles_{r}.csv", delimiter=",", skiprows=1)
        ax = axes[0, Res.index(Re)]
        ax.plot(p[:, 0], cav.GHIA_Y[1:-1], ".-", label=f"u(y), {scheme}, L/dx = {res}")
        ax.plot(cav.GHIA_X[1:-1], p[:, 1], ".-", label=f"v(x), {scheme}, L/dx = {res}")
        ref_u, ref_v, _ = best(Re)
        axes[1, Res.index(Re)].plot(cav.GHIA_Y[1:-1], p[:, 0] - ref_u[1:-1], ".-",
                                    label=f"{scheme}, L/dx = {res}")
        axes[2, Res.index(Re)].plot(cav.GHIA_X[1:-1], p[:, 1] - ref_v[1:-1], ".-",
                                    label=f"{scheme}, L/dx = {res}")
    for Re in Res:
        ax = axes[0, Res.index(Re)]
        ax.plot(cav.GHIA_U[Re], cav.GHIA_Y, "ko", mfc="none", label="Ghia u(y)")
        ax.plot(cav.GHIA_X, cav.GHIA_V[Re], "ks", mfc="none", label="Ghia v(x)")
        if Re in cav.BOTELLA_U:
            ax.plot(cav.BOTELLA_U[Re], cav.GHIA_Y, "k+", label="Botella & Peyret u(y)")
            ax.plot(cav.GHIA_X, cav.BOTELLA_V[Re], "kx", label="Botella & Peyret v(x)")
        if Re in cav.EXTREMA:
            ref = cav.EXTREMA[Re]
            ax.plot([ref["u_min"][0]], [ref["u_min"][1]], "r*", label=f"extrema, "
                    f"{cav.EXTREMA_SOURCE[Re]}")
            ax.plot([ref["v_max"][1], ref["v_min"][1]], [ref["v_max"][0], ref["v_min"][0]],
                    "r*")
        ax.set(title=f"Re = {Re}", xlabel="u/U  |  x/L", ylabel="y/L  |  v/U")
        ax.legend(fontsize=6)
        ref_u, ref_v, name = best(Re)
        for row, c, ref, ghia, at in ((1, "u", ref_u, cav.GHIA_U[Re], cav.GHIA_Y),
                                      (2, "v", ref_v, cav.GHIA_V[Re], cav.GHIA_X)):
            ax = axes[row, Res.index(Re)]
            if ghia is not ref:
                ax.plot(at[1:-1], (ghia - ref)[1:-1], "ko--", mfc="none",
                        label="Ghia et al. 1982")
            ax.axhline(0.0, color="k", lw=0.5)
            ax.set(title=f"Re = {Re}: {c} \u2212 {name} at Ghia's points",
                   xlabel="y/L" if c == "u" else "x/L", ylabel=f"\u0394{c}/U")
            ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(HERE / "cavity.png", dpi=100)
    lines += [""] + extrema_table(runs) + [""] + botella_table(runs)
    (HERE / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def signed(v: float) -> str:
    """v with 4 decimals and a sign (a minus sign, not a hyphen)."""
    return f"{v:+.4f}".replace("-", "\u2212")


def extrema_table(runs: list) -> list:
    """The table of the centrelines' extrema (data/extrema_<tag>.csv) against the accurate
    solutions (lesph.cases.lid_driven_cavity.EXTREMA), with Ghia's own table beside them."""
    from lesph.cases import lid_driven_cavity as cav
    keys = ("u_min", "v_max", "v_min")
    out = ["## The centrelines' extrema against accurate solutions", "",
           "The minimum of u on x = L/2 and the extremes of v on y = L/2 (in units of U, where "
           "in units of L), each found on 481 Shepard-interpolated samples and refined by a "
           "parabola (`lesph.cases.lid_driven_cavity.centreline_extrema`), at the end of the "
           "run; Δ: the run's minus the accurate solution's.  Accurate solutions: Re = 100, "
           "Marchi, Suero & Araki 2009 (1024² finite volumes, Richardson-extrapolated); "
           "Re = 1 000, Botella & Peyret 1998 (spectral).  Ghia's row is the extreme value of "
           "its table (at a table point), the reference the main table measures against.  Only "
           "the runs whose last snapshot was read have this row (`extrema_<tag>.csv`).", "",
           "| scheme | Re | L/dx | u min (y) | Δ | v max (x) | Δ | v min (x) | Δ |",
           "|---|---|---|---|---|---|---|---|---|"]
    for Re in sorted(cav.EXTREMA):
        ref = cav.EXTREMA[Re]

        def cells(ext):
            return " | ".join(f"{signed(ext[k][0])} ({ext[k][1]:.4f}) | "
                              f"{signed(ext[k][0] - ref[k][0])}" for k in keys)
        out.append(f"| {cav.EXTREMA_SOURCE[Re]} | {Re} | | " + " | ".join(
            f"{signed(ref[k][0])} ({ref[k][1]:.4f}) | " for k in keys) + " |")
        ghia = {}
        for k, (tab, at) in {"u_min": (cav.GHIA_U[Re], cav.GHIA_Y),
                             "v_max": (cav.GHIA_V[Re], cav.GHIA_X),
                             "v_min": (cav.GHIA_V[Re], cav.GHIA_X)}.items():
            i = int(np.argmax(tab) if k == "v_max" else np.argmin(tab))
            ghia[k] = (float(tab[i]), float(at[i]))
        out.append(f"| Ghia, Ghia & Shin 1982 (129²) | {Re} | | {cells(ghia)} |")
        for r in runs:
            scheme, rest = r.split("_Re")
            if int(rest.split("_")[0]) != Re or not (DATA / f"extrema_{r}.csv").exists():
                continue
            out.append(f"| {scheme} | {Re} | {rest.split('_')[1]} | "
                       f"{cells(read_extrema(DATA / f'extrema_{r}.csv'))} |")
    return out


def botella_table(runs: list) -> list:
    """The table of the Re = 1 000 centrelines at Ghia's points (data/profiles_<tag>.csv)
    against Botella & Peyret's spectral solution there, with Ghia's own deviation from it."""
    from lesph.cases import lid_driven_cavity as cav
    k = slice(1, -1)
    out = ["## Re = 1 000 against Botella & Peyret 1998 at Ghia's points", "",
           "RMS / maximum deviation in units of U over Ghia's 15 interior points of each "
           "centreline, from the spectral solution of Botella & Peyret 1998 (their Tables 9 "
           "and 10, mirrored to this lid's direction) and, beside it, from Ghia's table (the "
           "main table's numbers); the first row is Ghia's table against the spectral "
           "solution.", "",
           "| scheme | L/dx | u from B&P | v from B&P | u from Ghia | v from Ghia |",
           "|---|---|---|---|---|---|"]

    def pair(line, ref):
        return "{:.4f} / {:.4f}".format(*cav.deviation(line, ref[k]))
    out.append(f"| Ghia, Ghia & Shin 1982 (129²) | | "
               f"{pair(cav.GHIA_U[1000][k], cav.BOTELLA_U[1000])} | "
               f"{pair(cav.GHIA_V[1000][k], cav.BOTELLA_V[1000])} | | |")
    for r in runs:
        scheme, rest = r.split("_Re")
        if int(rest.split("_")[0]) != 1000:
            continue
        p = np.loadtxt(DATA / f"profiles_{r}.csv", delimiter=",", skiprows=1)
        out.append(f"| {scheme} | {rest.split('_')[1]} | {pair(p[:, 0], cav.BOTELLA_U[1000])} | "
                   f"{pair(p[:, 1], cav.BOTELLA_V[1000])} | {pair(p[:, 0], cav.GHIA_U[1000])} | "
                   f"{pair(p[:, 1], cav.GHIA_V[1000])} |")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", nargs="+", default=["delta_sph+shifting", "ql_delta_les"],
                    help="scheme names; name+flag sets one of its boolean parameters "
                         "(delta_sph+shifting)")
    ap.add_argument("--Re", type=float, nargs="+", default=[100.0])
    ap.add_argument("--res", type=int, nargs="+", default=[100])
    ap.add_argument("--t-end", type=float,
                    help="tU/L at the end (default: 20 for Re = 100, 30 otherwise)")
    ap.add_argument("--table", action="store_true")
    ap.add_argument("--from-run", type=Path, nargs="+", metavar="RUN_DIR",
                    help="the history of `lesph run lid_driven_cavity` run directories")
    ap.add_argument("--backend", default="cpu", choices=("cpu", "cuda"))
    ap.add_argument("--budget-s", type=float, default=math.inf,
                    help="wall seconds for all the runs of this command (a GPU call): a run "
                         "still going then stops, its history to the last whole L/U kept")
    ap.add_argument("--data", type=Path, default=DATA,
                    help=f"where the runs' histories go (default {DATA}; the table reads there)")
    a = ap.parse_args()
    deadline = time.perf_counter() + a.budget_s
    blew_up = []
    if a.from_run:
        for d in a.from_run:
            from_run(d, a.data)
    elif not a.table:
        from lesph.backends import BackendUnavailable, require
        try:
            require(a.backend)
        except BackendUnavailable as e:
            raise SystemExit(f"run.py: error: {e}") from None
        for s in a.scheme:
            for Re in a.Re:
                for r in a.res:
                    t_end = a.t_end if a.t_end is not None else 20.0 if Re == 100 else 30.0
                    if run(s, Re, r, t_end, a.backend, deadline, a.data) == "blew up":
                        blew_up.append(f"{s} at Re {Re:g}, L/dx {r}")
    if a.data == DATA:
        table()
    if blew_up:
        raise SystemExit(f"run.py: error: blew up: {', '.join(blew_up)}")


if __name__ == "__main__":
    main()
