"""The Poiseuille case: its series solution, and a short start-up run against it."""

import numpy as np
import pytest

from lesph.cases import poiseuille
from lesph.runconfig import resolve
from lesph.simulation import Simulation


def start_up(scheme: str, walls: str) -> Simulation:
    """The channel at H/dx = 20 run to t = 0.1 H^2/nu (80 steps)."""
    sim = Simulation(resolve({"case": "poiseuille", "scheme": scheme,
                              "poiseuille": {"H_dx": 20, "walls": walls},
                              "time": {"t_end": 0.1}, "output": {"snapshot_every": 0.0}}))
    sim.initialise()
    while sim.t < 0.1 * (1 - 1e-12):
        sim.step()
    return sim


def test_series_solves_the_start_up_problem():
    """u(y, 0) = 0, u(0, t) = u(H, t) = 0, u(H/2, t -> inf) = U, and du/dt = F + nu u''
    (centred differences in y and t) in the interior, to their truncation errors."""
    cp = resolve({"case": "poiseuille"})["poiseuille"]
    H, nu, F = cp["H"], cp["nu"], cp["F"]
    U = poiseuille.centreline_speed(cp)
    y = np.linspace(0, H, 41)
    assert np.abs(poiseuille.exact(cp, y, 0.0)).max() < 1e-6 * U
    assert np.abs(poiseuille.exact(cp, np.array([0.0, H]), 0.05)).max() < 1e-12 * U
    assert poiseuille.exact(cp, np.array([H / 2]), 10 * H * H / nu)[0] == pytest.approx(U, 1e-12)
    t, dt, dy = 0.05 * H * H / nu, 1e-6 * H * H / nu, 1e-3 * H
    yi = np.linspace(0.1, 0.9, 9) * H
    dudt = (poiseuille.exact(cp, yi, t + dt) - poiseuille.exact(cp, yi, t - dt)) / (2 * dt)
    d2u = (poiseuille.exact(cp, yi + dy, t) - 2 * poiseuille.exact(cp, yi, t)
           + poiseuille.exact(cp, yi - dy, t)) / dy ** 2
    np.testing.assert_allclose(dudt, F + nu * d2u, atol=1e-5 * F)


@pytest.mark.parametrize("scheme", ["delta_sph", "ql_delta_les"])
def test_start_up_follows_the_series(scheme):
    """H/dx = 20 to t = 0.1 H^2/nu (80 steps): max_f |u_f - u(y_f, t)| / U below 1 % (measured
    0.4-0.6 %; validation/poiseuille has every scheme and resolution)."""
    sim = start_up(scheme, "no_slip")
    st, cp = sim.state, sim.case_params
    fl = st.kind == 0
    err = np.abs(st.u[0, fl] - poiseuille.exact(cp, st.x[1, fl], sim.t))
    assert err.max() < 0.01 * poiseuille.centreline_speed(cp)
    assert np.abs(st.u[1, fl]).max() < 1e-3 * poiseuille.centreline_speed(cp)


def test_free_slip_walls_let_the_channel_accelerate_as_a_plug():
    """Free-slip walls (tangential u~ = the fluid's mean: no shear): the exact solution is the
    plug u = F t, v = 0; after 80 steps (H/dx = 20) every fluid particle has it to 1e-8
    relative (measured 1.2e-10: round-off and the O(Ma^2) compressibility)."""
    sim = start_up("delta_sph", "free_slip")
    st, cp = sim.state, sim.case_params
    fl = st.kind == 0
    plug = cp["F"] * sim.t
    assert np.abs(st.u[0, fl] - plug).max() < 1e-8 * plug
    assert np.abs(st.u[1, fl]).max() < 1e-5 * plug
