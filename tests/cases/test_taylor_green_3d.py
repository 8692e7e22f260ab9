import numpy as np
import pytest

from lesph.cases import taylor_green_3d as tg3
from lesph.config import ConfigError
from lesph.runconfig import resolve
from lesph.simulation import Simulation


def _sim(scheme, L_dx, **case):
    p = resolve({"case": "taylor_green_3d", "scheme": scheme,
                 "taylor_green_3d": {"L_dx": L_dx, "Re": 100.0} | case})
    sim = Simulation(p)
    sim.initialise()
    return p, sim


def _rates(sim):
    st = sim.state
    return sim.scheme.rhs(st.x, st.u, st.rho, st.m, sim.nlist)


def test_initial_field():
    p, sim = _sim("delta_sph", 16)
    st = sim.state
    assert st.x.shape == (3, 16 ** 3) and sim.setup.dim == 3
    E = 0.5 * np.sum(st.m * np.sum(st.u ** 2, axis=0))
    # lattice sums of the trigonometric products are exact; m varies only by p / c0^2
    assert E == pytest.approx(tg3.initial_kinetic_energy(p["taylor_green_3d"], sim.setup),
                              rel=1e-12)
    assert np.all(st.u[2] == 0.0)


def test_initial_decay_rate_converges_to_exact():
    """dE_K/dt(0) = -6 nu k^2 E_K(0) (Re = 100, delta-SPH): 2.7 % off at L/dx = 24 and 1.0 % at
    32 when written (the nonlinear and pressure terms do no work at t = 0 in the
    incompressible limit)."""
    err = []
    for L_dx in (24, 32):
        p, sim = _sim("delta_sph", L_dx)
        st = sim.state
        dE = np.sum(st.m * np.sum(st.u * _rates(sim).dudt, axis=0))
        err.append(abs(dE / tg3.initial_decay_rate(p["taylor_green_3d"], sim.setup) - 1.0))
    assert err[0] < 0.04 and err[1] < 0.015 and err[1] < 0.5 * err[0], err


@pytest.mark.parametrize("scheme", ["ql_delta_les", "delta_les", "sps", "delta_sph"])
def test_3d_schemes_conserve_momentum(scheme):
    p, sim = _sim(scheme, 16, perturb=0.3)
    st = sim.state
    a = _rates(sim).dudt
    assert np.isfinite(a).all()
    P = np.abs(np.sum(st.m * a, axis=1))
    assert P.max() < 1e-13 * np.sum(st.m * np.abs(a)), P


def test_3d_errors_name_the_section():
    with pytest.raises(ConfigError, match="taylor_green_3d.L_dx"):
        resolve({"case": "taylor_green_3d", "taylor_green_3d": {"L_dx": 10}})
