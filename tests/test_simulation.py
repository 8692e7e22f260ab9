"""Whole-run properties: momentum drift, restart and thread-count reproducibility."""

import numpy as np
import pytest

from lesph.app import start
from lesph.runconfig import resolve
from lesph.simulation import Simulation


def tg_params(**over):
    raw = {"scheme": "delta_sph",
           "taylor_green": {"L_dx": 24, "start": "lattice", "perturb": 0.2, "Re": 100.0},
           # C_a pinned: the schedule tests count steps of the C_a = 1 rule
           "time": {"t_end": 10.0, "cfl_acoustic": 1.0},
           "output": {"snapshot_every": 0.0, "checkpoint_every": 0.0}}
    for k, v in over.items():
        if "__" not in k:          # a top-level key (scheme)
            raw[k] = v
            continue
        sec, key = k.split("__")
        raw.setdefault(sec, {})[key] = v
    return resolve(raw)


def state_of(sim):
    """State in particle-id order (runs may reorder particles differently in memory)."""
    st = sim.state
    o = np.argsort(st.id)
    return {"x": st.x[:, o], "u": st.u[:, o], "rho": st.rho[o]}


def test_momentum_drift_500_steps():
    sim = Simulation(tg_params(time__max_steps=500))
    sim.initialise()
    sim.run(progress=False)
    assert sim.step_count == 500
    s = sim.summary()
    P = np.array([s["P_x"], s["P_y"]])
    cols = sim.series_columns()
    P0 = np.array([sim.series[0][cols.index("P_x")], sim.series[0][cols.index("P_y")]])
    assert np.abs(P - P0).max() <= 1e-12 * s["sum_m_abs_u"]
    # the particles moved and reordered: the test is not trivially on a frozen lattice
    assert sim.nlist.builds > 5


def test_thread_count_bitwise():
    import numba
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.fail("this test needs Numba to allow 2 threads (NUMBA_NUM_THREADS >= 2)")
    out = []
    for threads in (1, 2):
        sim = Simulation(tg_params(time__max_steps=10, numerics__threads=threads))
        assert sim.threads == threads
        sim.initialise()
        sim.run(progress=False)
        out.append(state_of(sim))
    for k in out[0]:
        assert np.array_equal(out[0][k], out[1][k]), k


def test_snapshots_land_on_their_times(tmp_path):
    sim = start(tg_params(time__t_end=0.05, output__snapshot_every=0.01), tmp_path / "r",
                progress=False)
    times = [t for t, _ in sim.out.pvd.entries]
    assert times == pytest.approx([0.0, 0.01, 0.02, 0.03, 0.04, 0.05], abs=1e-15)
    assert sim.t == 0.05


def test_coincident_particles_give_finite_rates():
    sim = Simulation(tg_params())
    sim.initialise()
    st = sim.state
    st.x[:, 1] = st.x[:, 0]
    st.u[:, 1] = -st.u[:, 0]
    sim.nlist.build(st.x)
    r = sim.scheme.rhs(st.x, st.u, st.rho, st.m, sim.nlist)
    assert np.isfinite(r.dudt).all() and np.isfinite(r.drhodt).all()


def test_stepping_by_hand_passes_snapshot_times():
    """step() without run() must not stall on a snapshot time it landed on."""
    sim = Simulation(tg_params(output__snapshot_every=0.01))
    sim.initialise()
    while sim.t < 0.03 and sim.step_count < 100:
        sim.step()
    assert sim.t >= 0.03 and sim.step_count < 100


@pytest.mark.parametrize("scheme", ["ql_delta_les", "sps"])
def test_energy_budget_in_time_series(scheme):
    """The run's time series carries the heats; E_K + E_C + sum Q closes on E(0) to far below
    the energy dissipated (RK4 error only); with the budget off the columns are NaN and the
    solution agrees to round-off (the budget sums are side computations)."""
    from lesph import budget
    sims = []
    for on in (True, False):
        sim = Simulation(tg_params(time__max_steps=40, numerics__energy_budget=on,
                                   scheme=scheme))
        sim.initialise()
        sim.run(progress=False)
        sims.append(sim)
    cols = sims[0].series_columns()
    row = dict(zip(cols, sims[0].series[-1]))
    dissipated = row["Q_nu"] + row["Q_T"] + row["Q_delta"]
    assert dissipated > 0.1 * row["E_K"]
    assert abs(row["E_residual"]) < 1e-3 * dissipated
    first = dict(zip(cols, sims[0].series[0]))
    assert all(first[q] == 0.0 for q in budget.HEATS) and first["E_residual"] == 0.0
    off = dict(zip(cols, sims[1].series[-1]))
    assert all(np.isnan(off[q]) for q in budget.HEATS + ("E_residual",))
    a, b = state_of(sims[0]), state_of(sims[1])
    assert np.abs(a["u"] - b["u"]).max() < 1e-10
