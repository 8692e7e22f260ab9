import numpy as np
import pytest

from lesph.config import ConfigError
from lesph.runconfig import resolve
from lesph.simulation import Simulation


def test_initial_state_and_two_steps(tmp_path, monkeypatch):
    monkeypatch.setenv("LESPH_CACHE", str(tmp_path))
    p = resolve({"case": "decaying_turbulence", "decaying_turbulence": {"L_dx": 24}})
    assert p["scheme"] == "ql_delta_les"                 # the case's default scheme
    sim = Simulation(p)
    sim.initialise()
    st = sim.state
    k0 = 8 * np.pi
    assert np.allclose(st.u[0], np.sin(k0 * st.x[0]) * np.cos(k0 * st.x[1]), atol=1e-14)
    assert np.allclose(st.u[1], -np.cos(k0 * st.x[0]) * np.sin(k0 * st.x[1]), atol=1e-14)
    assert np.allclose(st.m, st.rho / st.n, rtol=1e-14)  # m_i = rho_i(0) L^2 / N
    # packed, not a lattice: distinct x coordinates
    assert np.unique(np.round(st.x[0], 12)).size > st.n // 2
    sim.step()
    sim.step()
    assert sim.step_count == 2 and np.isfinite(sim.state.u).all()


def test_errors_name_the_case_section():
    with pytest.raises(ConfigError, match="decaying_turbulence.L_dx"):
        resolve({"case": "decaying_turbulence", "decaying_turbulence": {"L_dx": 10}})
