"""The dam-break case: its probes against an independent evaluation, a short collapse, bad input."""

import math
import numpy as np
import pytest

from lesph.cases import dam_break, lid_driven_cavity
from lesph.config import ConfigError
from lesph.particles import FLUID
from lesph.runconfig import resolve
from lesph.simulation import Simulation


def column(scheme="delta_sph", **case) -> Simulation:
    sim = Simulation(resolve({"case": "dam_break", "scheme": scheme,
                              "dam_break": {"H_dx": 20, **case},
                              "output": {"snapshot_every": 0.0}}))
    sim.initialise()
    return sim


def host_pressure(sim, points):
    """The Shepard interpolation of the fluid's EOS pressure at ``points``, evaluated on the host
    by the cavity case's centreline interpolation (an independent code path)."""
    st, s = sim.state, sim.setup
    fl = st.kind == FLUID
    p = s.c0 ** 2 * (st.rho[fl] - s.rho0)
    return lid_driven_cavity.centreline(st.x[:, fl], p[None, :], st.m[fl] / st.rho[fl], points,
                                        s.h)[0]


def test_gauge_pressure_is_the_shepard_interpolation_of_the_fluid():
    """At t = 0: inside the column and on the upstream wall's face the probe equals the host
    interpolation to round-off and the hydrostatic rho0 g (H - y) within 2 % of rho0 g H (the
    face: 5 %, half a support); a point above the water is dry (0)."""
    sim = column()
    cp, s = sim.case_params, sim.setup
    scale = dam_break.scales(cp)["p"]
    H = cp["H"]
    pts = np.array([[0.05 * H, 0.25 * H, 0.0, 0.25 * H], [0.5 * H, 0.3 * H, 0.1 * H, 1.3 * H]])
    host = host_pressure(sim, pts[:, :3])
    for k in range(pts.shape[1]):
        p = sim.diagnostics.point_value(sim.state.x, sim.state.rho, sim.state.m,
                                           sim.state.kind, tuple(pts[:, k]), s.rho0, s.c0, s.h)
        if k == 3:
            assert p == 0.0
            continue
        assert p == pytest.approx(host[k], rel=1e-12)
        tol = 0.05 if pts[0, k] == 0.0 else 0.02
        assert abs(p - s.rho0 * cp["g"] * (H - pts[1, k])) < tol * scale


def test_front_is_the_waters_edge():
    """front = max_f x_f + dx/2: exactly the column width a at the start, and the host maximum
    after the column has begun to fall."""
    sim = column()
    a = dam_break.geometry(sim.case_params)["fluid"][1][0]
    sim.record()
    cols = sim.series_columns()
    assert sim.series[-1][cols.index("front")] == pytest.approx(a, rel=1e-14)
    for _ in range(40):
        sim.step()
    sim.record()
    st = sim.state
    edge = st.x[0, st.kind == FLUID].max() + 0.5 * sim.setup.dx
    assert sim.series[-1][cols.index("front")] == edge
    assert edge > a + 0.5 * sim.setup.dx


@pytest.mark.parametrize("scheme", ["delta_sph", "ql_delta_les"])
def test_collapse_keeps_mass_and_closes_the_budget(scheme):
    """A short collapse (t = 0.6 sqrt(H/g)): the mass is exact, the walls do not move, the
    column has given potential energy to kinetic energy and lost some, E_P(0) - E_P - E_K > 0,
    and the budget's closure residual is below 0.1 % of the energy the fall released,
    E_P(0) - E_P.  (The residual is made in the first ~20 steps, the impulsive release; the
    validation measures it against the energy dissipated over a whole run.)"""
    sim = column(scheme)
    st = sim.state
    def walls(st):          # wall positions by particle id (storage is reordered by cell)
        w = st.kind != FLUID
        return st.x[:, w][:, np.argsort(st.id[w])]
    m0, xw0 = math.fsum(st.m), walls(st).copy()
    t_end = 0.6 * dam_break.scales(sim.case_params)["t"]
    sim.record()
    while sim.t < t_end:
        sim.step()
    sim.record()
    cols = sim.series_columns()
    first, last = (dict(zip(cols, r)) for r in (sim.series[0], sim.series[-1]))
    assert math.fsum(st.m) == m0          # (reordered by cell at rebuilds: an exact sum)
    np.testing.assert_array_equal(walls(sim.state), xw0)
    assert last["E_K"] > 0.1 * (first["E_P"] - last["E_P"])
    lost = first["E_P"] - last["E_P"] - last["E_K"]
    assert lost > 0
    assert abs(last["E_residual"]) < 1e-3 * (first["E_P"] - last["E_P"])


@pytest.mark.parametrize("case, what", [
    ({"width": 3.0}, "water column"),
    ({"tank_height": 0.8}, "water column"),
    ({"wall_layers": 2}, "wall_layers"),
    ({"Ma": 0.2}, "Ma"),
])
def test_bad_geometry_is_refused_in_one_line(case, what):
    with pytest.raises(ConfigError) as e:
        sim = Simulation(resolve({"case": "dam_break", "dam_break": case}))
        sim.initialise()
    assert what in str(e.value) and "\n" not in str(e.value)


def test_front_errors_against_martin_and_moyce():
    """Martin & Moyce's own table as the run's series scores 0 on both clocks; the table released
    0.25 earlier (in T) scores 0 on theirs with dT = 0.25, and on ours errs by at least the
    table's smallest slope dZ/dT times 0.25 at every point."""
    cp = resolve({"case": "dam_break"})["dam_break"]
    a = dam_break.geometry(cp)["fluid"][1][0]
    T = np.concatenate([[0.0], dam_break.MARTIN_MOYCE_T])
    Z = np.concatenate([[1.0], dam_break.MARTIN_MOYCE_Z])
    t = dam_break.martin_moyce_T(cp, 1.0) ** -1 * T
    e = dam_break.front_errors(cp, t, Z * a)
    assert e["dT"] == pytest.approx(0.0, abs=1e-12)
    for clock in ("ours", "theirs"):
        assert e[clock]["max"] < 1e-12 and e[clock]["points"] == 15
    shift = 0.25 / dam_break.martin_moyce_T(cp, 1.0)
    e = dam_break.front_errors(cp, t - shift, Z * a)
    assert e["dT"] == pytest.approx(0.25, rel=1e-12)
    assert e["theirs"]["max"] < 1e-12
    slope = (np.diff(dam_break.MARTIN_MOYCE_Z) / np.diff(dam_break.MARTIN_MOYCE_T)).min()
    assert np.all(e["ours"]["dZ"][1:] > 0.25 * slope * 0.999)


def test_verdict_reports_an_impact_only_once_the_surge_reached_the_wall():
    """Before the front is within dx of the downstream wall the line says the water has not
    arrived (no 'peak' of a dry gauge); after, the peak and its time are the series' own."""
    params = resolve({"case": "dam_break", "dam_break": {"H_dx": 20}})["dam_break"]
    g = dam_break.geometry(params)
    wall, dx = g["inner"][1][0], g["dx"]
    sc = dam_break.scales(params)
    t = np.linspace(0.0, 0.3, 7)
    dry = {"t": t, "front": np.linspace(0.15, wall - 2 * dx, 7), "p_gauge1": np.zeros(7)}
    line = dam_break.verdict(params, None, dry)
    assert "has not reached the downstream wall" in line and "peak" not in line
    p = np.array([0, 0, 0, 0.5, 1.7, 0.9, 0.4]) * sc["p"]
    wet = {"t": t, "front": np.minimum(np.linspace(0.15, wall + dx, 7), wall), "p_gauge1": p}
    line = dam_break.verdict(params, None, wet)
    k = int(np.flatnonzero(wet["front"] >= wall - dx)[0])
    assert f"reached the wall at t sqrt(g/H) = {t[k] / sc['t']:.3g}" in line
    assert f"peak p/(rho0 g H) = 1.7 at t sqrt(g/H) = {t[4] / sc['t']:.3g}" in line
