"""SPS (Dalrymple & Rogers 2006): conservation, the stress on a linear shear, Shepard filter."""

import math

import numpy as np
import pytest

from lesph.domain import Box
from lesph.neighbours import NeighbourList
from lesph.schemes.base import Setup
from lesph.schemes.sps import SPS
from helpers import BE, defaults, lattice, random_state

PARAMS = defaults(SPS)


@pytest.mark.parametrize("dim,n,seed", [(2, 24, 0), (2, 24, 1), (3, 14, 0)])
@pytest.mark.parametrize("terms", [("pressure",), ("viscous",), ("sps",), None])
def test_momentum_conserved_per_term(terms, dim, n, seed):
    setup, nl, x, u, rho, m = random_state(dim, n, seed)
    r = SPS(PARAMS, setup, BE).rhs(x, u, rho, m, nl, terms)
    f = m * r.dudt
    scale = np.sqrt((f * f).sum(axis=0)).sum()
    assert scale > 0
    assert np.abs(f.sum(axis=1)).max() <= 1e-13 * scale


def shear_response(x, dx, gamma=3.0):
    """SPS on u = (gamma y, 0) at positions x in a box periodic in x only; returns, on particles
    away from the faces, (|S|, nu_t, tau/rho components) and their analytic values
    (gamma, nu_t, tau_xy/rho, tau_xx/rho)."""
    box = Box((0.0, 0.0), (1.0, 1.0), (True, False))
    setup = Setup(dim=2, box=box, dx=dx, h=2 * dx, rho0=1.0, c0=10.0, nu=0.01, U=1.0)
    nl = NeighbourList(box, 4 * dx, 0.0, BE)
    nl.build(x)
    u = np.vstack([gamma * x[1], np.zeros_like(x[1])])
    rho = np.full(x.shape[1], 1.02)
    sch = SPS(PARAMS, setup, BE)
    sch.rhs(x, u, rho, rho * dx * dx, nl)
    inner = (x[1] > 4 * dx) & (x[1] < 1 - 4 * dx)
    Delta = dx / math.sqrt(2)
    nu_t = (0.12 * Delta) ** 2 * gamma
    A = sch.last["A"][:, inner] * rho[inner]               # stored tau/rho^2 -> tau/rho
    iso = -(2.0 / 3.0) * 0.0066 * Delta ** 2 * gamma ** 2
    return (sch.last["S_norm"][inner], sch.last["nu_t"][inner], A), (gamma, nu_t, nu_t * gamma, iso)


def test_stress_on_linear_shear():
    """u = (gamma y, 0): S_xy = gamma/2, |S| = |gamma|, tr S = 0, so
    tau_xy/rho = nu_t gamma, tau_xx/rho = tau_yy/rho = -(2/3) C_I Delta^2 gamma^2,
    nu_t = (C_s Delta)^2 |gamma|, Delta = dx/sqrt(2).  Plain (unrenormalised) gradient: exact to
    the lattice moment B = 0.9992 I, i.e. 1e-3, on particles away from the non-periodic faces."""
    x, dx = lattice(32)
    (S, nu, A), (gamma, nu_t, txy, iso) = shear_response(x, dx)
    assert S == pytest.approx(gamma, rel=1e-3)
    assert nu == pytest.approx(nu_t, rel=1e-3)
    assert A[1] == pytest.approx(txy, rel=2e-3) and np.allclose(A[1], A[2])
    assert A[0] == pytest.approx(iso, rel=2e-3) and A[3] == pytest.approx(iso, rel=2e-3)


def test_stress_on_linear_shear_packed_particles():
    """The same shear on packed particles (L/dx = 30): the plain SPS gradient is not
    renormalised, so it is exact only to the particle disorder; measured max errors 0.49 % in
    |S| and nu_t, 0.97 % in tau_xy, 1.5 % in tau_xx (bounds 1 %, 2 %, 3 %)."""
    from lesph.packing import pack
    x = pack(30, dim=2, seed=4).x.copy()
    x[1] = np.clip(x[1], 0.0, np.nextafter(1.0, 0.0))
    (S, nu, A), (gamma, nu_t, txy, iso) = shear_response(x, 1.0 / 30)
    assert np.abs(S / gamma - 1).max() < 0.01
    assert np.abs(nu / nu_t - 1).max() < 0.01
    assert np.abs(A[1] / txy - 1).max() < 0.02
    assert np.abs(A[0] / iso - 1).max() < 0.03 and np.abs(A[3] / iso - 1).max() < 0.03


def test_shepard_filter():
    """On a uniform periodic lattice summation density returns rho0 to 1e-12; on noisy
    densities the filter reduces the noise."""
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation
    sim = Simulation(resolve({"scheme": "sps", "sps": {"shepard_every": 1},
                              "taylor_green": {"L_dx": 24, "start": "lattice"}}))
    sim.initialise()
    st = sim.state
    st.rho[:] = 1.0
    st.m[:] = sim.setup.dx ** 2
    sim.step_count = 1
    sim.scheme.after_step(sim)
    assert np.abs(st.rho - 1.0).max() < 1e-12
    rng = np.random.default_rng(0)
    st.rho = 1.0 + 0.01 * rng.uniform(-1, 1, st.n)
    before = np.std(st.rho)
    sim.scheme.after_step(sim)
    assert np.std(sim.state.rho) < 0.5 * before
