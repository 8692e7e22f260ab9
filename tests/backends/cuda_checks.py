"""The CUDA backend against the CPU backend, the dense NumPy references and itself.

Not collected by a plain ``pytest`` (no GPU in CI): ``tests/backends/test_cuda_sim.py`` runs
this module in a child process under the numba-cuda simulator (NUMBA_ENABLE_CUDASIM=1, tiny
cases), and ``benchmarks/gpu/run.sh`` runs it on a real GPU with ``LESPH_CUDA_CHECKS=gpu``
(runs on the 150^2 packed Taylor-Green case and the 32^3 Taylor-Green vortex, 100 steps; and
on every case with walls, 50-200 steps).  ``LESPH_CUDA_REPORT=<file>`` appends one
JSON line per measured difference (the parity table of the closing notes).

Tolerances (relative to the largest value of each field):
    one right-hand side, CUDA vs CPU and vs the dense reference      1e-12
    a run of 5 steps (simulator) / 100 steps (GPU), CUDA vs CPU      1e-11 / 1e-9
    the cell sort, the neighbour table, two CUDA runs, a restart     exactly equal
"""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from lesph.backends import make
from lesph.neighbours import NeighbourList
from lesph.runconfig import resolve
from lesph.app import restart, start
from lesph.schemes import SCHEMES
from lesph.simulation import Simulation
from helpers import defaults, disordered, periodic_box
from schemes.test_reference import OVER, reference, state
from schemes import dense

GPU = os.environ.get("LESPH_CUDA_CHECKS") == "gpu"
REPORT = os.environ.get("LESPH_CUDA_REPORT")
SCHEME_NAMES = ["ql_delta_les", "delta_les", "delta_sph", "sps"]
TOL_RHS = 1e-12
TOL_RUN = 1e-9 if GPU else 1e-11

GPU_BE = make("cuda")
CPU_BE = make("cpu", 0)


def record(**row):
    if REPORT:
        with open(REPORT, "a") as f:
            f.write(json.dumps(row) + "\n")


def rel(a, b, floor=0.0) -> float:
    """max|a - b| / max(max|b|, floor); floor: the field's natural scale, for fields that are
    round-off where they vanish in exact arithmetic (the shifting du on a lattice)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(np.abs(b).max(), floor)
    return float(np.abs(a - b).max() / scale) if scale > 0 else float(np.abs(a).max())


def on_gpu(*arrays):
    return [GPU_BE.to_device(a) for a in arrays]


# ---------------------------------------------------------------------------- primitives
@pytest.mark.parametrize("dim", [2, 3])
def test_cell_sort_and_table_equal_the_cpu(dim):
    n = (150 if GPU else 20) if dim == 2 else (48 if GPU else 14)
    x, dx = disordered(n, dim=dim, amp=0.4, seed=3)
    box = periodic_box(dim=dim)
    nc = NeighbourList(box, 4 * dx, 0.5 * dx, CPU_BE)
    ng = NeighbourList(box, 4 * dx, 0.5 * dx, GPU_BE)
    (xd,) = on_gpu(x)
    for a, b, what in zip(nc.sort(x), ng.sort(xd), ("order", "cell_start", "coords")):
        assert np.array_equal(a, GPU_BE.to_host(b)), what
    order_c, order_g = nc.reorder_and_build(x), ng.reorder_and_build(xd)
    assert np.array_equal(order_c, GPU_BE.to_host(order_g))
    count = GPU_BE.to_host(ng.count)
    assert np.array_equal(nc.count, count)
    nbr = GPU_BE.to_host(ng.nbr)
    assert all(np.array_equal(nc.nbr[i, :c], nbr[i, :c]) for i, c in enumerate(count))
    record(check="cell sort and table", dim=dim, N=x.shape[1], equal=True)


def test_reductions():
    rng = np.random.default_rng(5)
    for n in (1, 7, 1000, 40000 if GPU else 3000):
        a = rng.normal(size=(3, n))
        d, = on_gpu(a)
        assert GPU_BE.max(d) == a.max() and GPU_BE.min(d) == a.min()
        assert GPU_BE.max_norm(d) == pytest.approx(CPU_BE.max_norm(a), rel=1e-15)
        assert rel(GPU_BE.sum(d), a.sum()) < 1e-13
        assert rel(GPU_BE.sum(d, axis=1), a.sum(axis=1)) < 1e-13
        p, = on_gpu(np.ascontiguousarray(a.T))
        assert rel(GPU_BE.sum(p, axis=0), a.T.sum(axis=0)) < 1e-13
        flags, = on_gpu(rng.integers(0, 3, n).astype(np.int8))
        assert GPU_BE.max(flags) == GPU_BE.to_host(flags).max()
    nan, = on_gpu(np.array([1.0, np.nan, 3.0]))
    assert np.isnan(GPU_BE.max(nan))          # NaN propagates, as NumPy's max
    empty, = on_gpu(np.zeros((2, 0)))
    assert GPU_BE.max_norm(empty) == 0.0 and GPU_BE.max(empty) == -np.inf


# ---------------------------------------------------------------------------- one RHS
def evaluate(name, dim, be, budget=True):
    setup, _, x, u, rho, m = state(dim)
    cls = SCHEMES[name.split("+")[0]]          # name+flag: tests/schemes/test_reference.py
    params = defaults(cls, **OVER.get(name, {}))
    sch = cls(params, setup, be)
    sch.budget = budget
    nl = NeighbourList(setup.box, 4 * setup.dx, 0.5 * setup.dx, be)
    xs = [be.to_device(a) for a in (x, u, rho, m)]
    nl.build(xs[0])
    r = sch.rhs(*xs, nl)
    out = {k: be.to_host(v).copy() for k, v in sch.last.items() if hasattr(v, "shape")}
    out["power"] = np.asarray(r.power)
    return setup, params, (x, u, rho, m), out, sch


# Every scheme in 2D, ql_delta_les in 3D; on the simulator the other three schemes' 3D RHS
# are marked slow (pytest -m slow): the bodies are the CPU's (their 3D physics is checked
# there against the same dense references and compiled to PTX by test_cuda_ptx), so each
# adds ~20 s of simulated threads and no new path through the CUDA backend.
SLOW_ON_SIM = () if GPU else (pytest.mark.slow,)
RHS_CASES = ([(s, 2) for s in SCHEME_NAMES] + [("ql_delta_les", 3)]
             + [pytest.param(s, 3, marks=SLOW_ON_SIM) for s in SCHEME_NAMES[1:]]
             + [pytest.param("delta_sph+shifting", 2, marks=SLOW_ON_SIM)])


@pytest.mark.parametrize("name,dim", RHS_CASES)
def test_one_rhs_equals_cpu_and_dense_reference(name, dim):
    setup, params, (x, u, rho, m), g, sch = evaluate(name, dim, GPU_BE)
    c = evaluate(name, dim, CPU_BE)[3]
    assert g.keys() == c.keys()
    errs = {k: rel(g[k], c[k]) for k in g if g[k].size}
    ref = reference(name.split("+")[0], setup, params, dense.Pairs(x, setup.box.length, setup.h),
                    u, rho, m)
    on = sch.default_terms()
    dudt = sum(v for (k, t), v in ref["terms"].items() if k == "dudt" and t in on)
    drho = sum(v for (k, t), v in ref["terms"].items() if k == "drhodt" and t in on)
    rates = dict(zip(("dxdt", "dudt", "drhodt"), sch.RATES))
    dense_errs = {"du/dt": rel(g[rates["dudt"]], dudt), "drho/dt": rel(g[rates["drhodt"]], drho)}
    if "D_norm" in g:
        dense_errs["||D||"] = rel(g["D_norm"], ref["D_norm"])
    if "du" in g:
        dense_errs["du"] = rel(g["du"], ref["du"])
    for k, v in errs.items():
        record(check="one RHS, CUDA vs CPU", scheme=name, dim=dim, N=x.shape[1], output=k,
               rel=v)
    for k, v in dense_errs.items():
        record(check="one RHS, CUDA vs dense", scheme=name, dim=dim, N=x.shape[1], output=k,
               rel=v)
    print(f"\n{name} {dim}D N={x.shape[1]}: worst vs CPU {max(errs.values()):.1e} "
          f"({max(errs, key=errs.get)}), vs dense {max(dense_errs.values()):.1e}")
    assert max(errs.values()) < TOL_RHS, errs
    assert max(dense_errs.values()) < TOL_RHS, dense_errs


# ---------------------------------------------------------------------------- runs
def case_params(backend, name, dim, **over):
    if dim == 2:
        case = "taylor_green"
        tg = {"L_dx": 150, "start": "packed"} if GPU else {"L_dx": 20, "start": "lattice",
                                                           "perturb": 0.2}
    else:
        case = "taylor_green_3d"
        tg = {"L_dx": 32 if GPU else 14}
    raw = {"case": case, "scheme": name, case: tg,
           # 14^3 on the simulator needs the 0.5 dx skin (three cells of R + skin)
           "numerics": {"backend": backend, "threads": 0} | (
               {} if GPU or dim == 2 else {"neighbour_skin": 0.5}),
           "time": {"max_steps": over.pop("steps", 100 if GPU else 5)}}
    for k, v in over.items():
        sec, key = k.split("__")
        raw.setdefault(sec, {})[key] = v
    return resolve(raw)


def run_steps(backend, name, dim, **over):
    """A run of max_steps steps; also returns every field of one right-hand side of the
    initial state."""
    sim = Simulation(case_params(backend, name, dim, **over))
    sim.initialise()
    st, be = sim.state, sim.backend
    r = sim.scheme.rhs(st.x, st.u, st.rho, st.m, sim.nlist)
    first = {k: be.to_host(v).copy() for k, v in sim.scheme.last.items() if hasattr(v, "shape")}
    first["power"] = np.asarray(r.power)
    for _ in range(sim.tp["max_steps"]):
        sim.step()
    sim.record()
    state_ = {f: be.to_host(getattr(sim.state, f)) for f in ("x", "u", "rho", "id")}
    return sim, state_, first


def series_errors(gs, cs) -> dict:
    """Per time-series column, max|CUDA - CPU| over the run on the column's scale."""
    cols = gs.series_columns()
    series = {col: (np.array([r[k] for r in gs.series], dtype=float),
                    np.array([r[k] for r in cs.series], dtype=float))
              for k, col in enumerate(cols) if col not in ("wall_s", "dt_limit")}
    errs = {}
    for col, (a, b) in series.items():
        # energies, heats and the residual on the scale of the kinetic energy (or of the
        # potential energy E_P under gravity, where the fluid hardly moves yet, as at a dam
        # break's release), momenta on that of sum m|u|: their own values are round-off for
        # some (Q_p is 0 in exact arithmetic) and E_C = sum m e(rho) loses digits to
        # cancellation in e(rho) near rho0
        energy = col in ("E_C", "E_residual") or col.startswith("Q_")
        E_scale = max(np.abs(series["E_K"][1]).max(), np.abs(series["E_P"][1]).max())
        # a force or velocity probe's components on the scale of their largest (one is
        # round-off where the flow is symmetric), a body's forces and moments on the scale of
        # all its loads (a turning cylinder's net force is round-off, its moment is not)
        body = col.split("_")[0]
        force = ([c for c in series if c.split("_")[0] == body and ("_F" in c or "_M" in c)]
                 if ("_F" in col or "_M" in col) else
                 [c for c in series if c[:-1] == col[:-1] and "_u" in col])
        ref = (np.array([E_scale]) if energy else
               series["sum_m_abs_u"][1] if col.startswith("P_") else
               np.concatenate([series[c][1] for c in force]) if force else b)
        if np.isfinite(b).all() and np.abs(ref).max() > 0:
            errs[col] = float(np.abs(a - b).max() / np.abs(ref).max())
    return errs


# runs: the quasi-Lagrangian scheme (shifting, per-stage L and ||D||), SPS (its Shepard
# filter between steps) and the 3D path; on the simulator the runs of delta_les and
# delta_sph are slow (a step launches the bodies whose RHS is checked above, through the
# same integrator as the other two)
# (the 3D run under -m slow on the simulator: the 3D bodies are checked by its right-hand side
# above, and the 3D simulator run was a sixth of this file's CI time)
RUNS = ([("ql_delta_les", 2), ("sps", 2),
         pytest.param("ql_delta_les", 3, marks=SLOW_ON_SIM)]
        + [pytest.param(s, 2, marks=SLOW_ON_SIM) for s in ("delta_les", "delta_sph")])


@pytest.mark.parametrize("name,dim", RUNS)
def test_run_equals_cpu(name, dim):
    gs, g, g1 = run_steps("cuda", name, dim)
    cs, c, c1 = run_steps("cpu", name, dim)
    # du vanishes on the unperturbed lattice of the 3D case: on the scale of U there
    first = {k: rel(g1[k], c1[k], gs.setup.U if k == "du" else 0.0) for k in g1 if g1[k].size}
    for k, v in first.items():
        record(check="one RHS of the case, CUDA vs CPU", scheme=name, dim=dim, N=gs.state.n,
               output=k, rel=v)
    assert max(first.values()) < TOL_RHS, {k: v for k, v in first.items() if v > TOL_RHS}
    assert np.array_equal(g["id"], c["id"]), "same particle order (same cell sorts)"
    errs = {f: rel(g[f], c[f]) for f in ("x", "u", "rho")} | series_errors(gs, cs)
    for k, v in errs.items():
        record(check=f"{gs.step_count} steps, CUDA vs CPU", scheme=name, dim=dim,
               N=gs.state.n, output=k, rel=v)
    print(f"\n{name} {dim}D {gs.step_count} steps N={gs.state.n}: worst "
          f"{max(errs.values()):.1e} ({max(errs, key=errs.get)})")
    assert max(errs.values()) < TOL_RUN, errs


# the cases with walls: (case, scheme, case parameters, steps); on the simulator the dam break
# alone (walls, gravity, the free-surface passes held per step, the probes), tiny and short
WALL_RUNS = ([("dam_break", "ql_delta_les", {"H_dx": 50, "width": 2.0, "tank_length": 5.366,
                                             "tank_height": 2.0}, 200),
              ("hydrostatic_tank", "delta_sph", {"H_dx": 40, "settle_steps": 50}, 100),
              ("lid_driven_cavity", "ql_delta_les", {"L_dx": 50}, 100),
              ("lid_driven_cavity", "delta_sph+shifting", {"L_dx": 50}, 100),
              ("poiseuille", "sps", {"H_dx": 40}, 100),
              ("duct", "delta_les", {"H_dx": 10}, 50),
              ("cylinder_array", "delta_sph", {"L_dx": 40}, 100),
              ("stokes_second", "delta_sph", {"H_dx": 40}, 100),
              ("taylor_couette", "delta_sph", {"gap_dx": 40}, 100)] if GPU else
             [("dam_break", "ql_delta_les", {"H_dx": 8}, 2),
              # the case files under -m slow (their delta_sph wall kernels cost the
              # simulator about 2 minutes)
              pytest.param("cylinder_array", "delta_sph", {"L_dx": 16}, 2,
                           marks=pytest.mark.slow),
              pytest.param("stokes_second", "delta_sph", {"H_dx": 10}, 2,
                           marks=pytest.mark.slow),
              pytest.param("taylor_couette", "delta_sph", {"gap_dx": 8}, 2,
                           marks=pytest.mark.slow)])
# the case files among them (examples/, the public case API: an obstacle's normals and force
# probe, a moving wall body, a turning one with moment and velocity probes)
CASE_FILES = {"cylinder_array", "stokes_second", "taylor_couette"}


@pytest.mark.parametrize("case,name,extra,steps", WALL_RUNS)
def test_wall_case_run_equals_cpu(case, name, extra, steps):
    """A run of a case with walls on the CUDA backend equals the CPU backend's: the state and
    every time-series column (the probes included)."""
    out = {}
    scheme, *flags = name.split("+")
    if case in CASE_FILES:
        from lesph.cases import load_file
        load_file(Path(__file__).resolve().parents[2] / "examples" / f"{case}.py")
    for backend in ("cuda", "cpu"):
        sim = Simulation(resolve({"case": case, "scheme": scheme, case: extra,
                                  scheme: {f: True for f in flags},
                                  "numerics": {"backend": backend, "threads": 0},
                                  "time": {"max_steps": steps}}))
        sim.initialise()
        sim.record()
        for _ in range(steps):
            sim.step()
            if sim.step_count % max(1, steps // 10) == 0:
                sim.record()
        out[backend] = sim, {f: sim.backend.to_host(getattr(sim.state, f))
                             for f in ("x", "u", "rho", "id")}
    (gs, g), (cs, c) = out["cuda"], out["cpu"]
    assert np.array_equal(g["id"], c["id"]), "same particle order (same cell sorts)"
    errs = {f: rel(g[f], c[f]) for f in ("x", "u", "rho")} | series_errors(gs, cs)
    for k, v in errs.items():
        record(check=f"{case}, {steps} steps, CUDA vs CPU", scheme=name, dim=gs.setup.dim,
               N=gs.state.n, output=k, rel=v)
    print(f"\n{case} {name} {steps} steps N={gs.state.n}: worst {max(errs.values()):.1e} "
          f"({max(errs, key=errs.get)})")
    assert max(errs.values()) < TOL_RUN, {k: v for k, v in errs.items() if v > 1e-13}


# on the simulator under -m slow: the restart check below compares two runs bitwise too
@pytest.mark.parametrize("_", [pytest.param(0, marks=SLOW_ON_SIM)])
def test_two_runs_are_bitwise_identical(_):
    _, a, _ = run_steps("cuda", "ql_delta_les", 2, steps=20 if GPU else 4)
    _, b, _ = run_steps("cuda", "ql_delta_les", 2, steps=20 if GPU else 4)
    for f in a:
        assert np.array_equal(a[f], b[f]), f
    record(check="two CUDA runs", scheme="ql_delta_les", dim=2, bitwise=True)


def test_restart_is_bitwise(tmp_path):
    n = 13 if GPU else 3
    opts = dict(numerics__neighbour_skin=1.0, output__snapshot_every=0.0)
    one = start(case_params("cuda", "ql_delta_les", 2, steps=2 * n, **opts), tmp_path / "one",
                progress=False)
    half = tmp_path / "half"
    start(case_params("cuda", "ql_delta_les", 2, steps=n, **opts), half, progress=False)
    two = restart(half, {"time.max_steps": 2 * n}, progress=False)
    assert one.step_count == two.step_count == 2 * n and one.t == two.t
    for f in ("x", "u", "rho", "id"):
        assert np.array_equal(one.backend.to_host(getattr(one.state, f)),
                              two.backend.to_host(getattr(two.state, f))), f
    assert np.array_equal(one.work, two.work)
    record(check="restart", scheme="ql_delta_les", dim=2, steps=2 * n, bitwise=True)
