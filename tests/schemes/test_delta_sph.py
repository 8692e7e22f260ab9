"""Conservation properties of the delta-SPH right-hand side on disordered periodic sets."""

import numpy as np
import pytest

from lesph.schemes.delta_sph import DeltaSPH
from helpers import BE, random_state


CASES = [(2, 24, 0), (2, 24, 1), (2, 24, 2), (3, 14, 0)]


@pytest.mark.parametrize("dim,n,seed", CASES)
@pytest.mark.parametrize("terms", [("pressure",), ("viscous",), None])
def test_momentum_conserved_per_term(dim, n, seed, terms):
    setup, nl, x, u, rho, m = random_state(dim, n, seed)
    r = DeltaSPH({"delta": 0.1}, setup, BE).rhs(x, u, rho, m, nl, terms)
    f = m * r.dudt
    scale = np.sqrt((f * f).sum(axis=0)).sum()
    assert scale > 0
    assert np.abs(f.sum(axis=1)).max() <= 1e-13 * scale


@pytest.mark.parametrize("dim,n,seed", CASES)
def test_diffusion_conserves_volume_weighted_density(dim, n, seed):
    setup, nl, x, u, rho, m = random_state(dim, n, seed)
    # a density field with large gradients so that the diffusion is far from zero
    rho = 1.0 + 0.01 * np.sin(2 * np.pi * 3 * x[0]) * np.cos(2 * np.pi * 2 * x[1])
    rho += 0.002 * np.random.default_rng(seed).uniform(-1, 1, rho.size)
    r = DeltaSPH({"delta": 0.1}, setup, BE).rhs(x, u, rho, m, nl, ("diffusion",))
    V = m / rho
    s = V * r.drhodt
    assert np.abs(s).sum() > 0
    assert abs(s.sum()) <= 1e-13 * np.abs(s).sum()
    assert np.all(r.dudt == 0.0)


def test_unknown_term_rejected():
    setup, nl, x, u, rho, m = random_state(2, 20, 0)
    with pytest.raises(ValueError, match="unknown delta_sph terms"):
        DeltaSPH({"delta": 0.1}, setup, BE).rhs(x, u, rho, m, nl, ("gravity",))


def test_diffusion_vanishes_for_linear_density_interior():
    """psi_ij . grad W sums vanish for a linear density (renormalised correction)."""
    setup, nl, x, u, rho, m = random_state(2, 30, 4)
    rho = 1.0 + 0.01 * (x[0] - 0.3 * x[1])
    r = DeltaSPH({"delta": 0.1}, setup, BE).rhs(x, u, rho, m, nl, ("diffusion",))
    R = 4 * setup.dx
    inner = np.all((x > 2 * R) & (x < 1 - 2 * R), axis=0)   # gradient and its neighbours interior
    assert inner.sum() > 20
    ref = setup.c0 * 0.1 * setup.h * 0.01 / setup.dx       # size of one pair contribution
    assert np.abs(r.drhodt[inner]).max() < 1e-10 * ref


def test_taylor_green_rates_match_analytic_on_perturbed_lattice():
    """At t = 0 the viscous term approximates -2 nu k^2 u and the pressure term -grad p / rho.

    On a perturbed lattice both agree with the exact Taylor-Green values within 2 % at
    L/dx = 100.  (On the unperturbed lattice the viscous term is 3.9 % too strong at any
    resolution: the square lattice's fourth kernel moment is anisotropic; see validation/.)"""
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation
    sim = Simulation(resolve({"scheme": "delta_sph", "taylor_green": {"L_dx": 100, "start": "lattice", "perturb": 0.3}}))
    sim.initialise()
    st = sim.state
    k = 2 * np.pi
    visc = sim.scheme.rhs(st.x, st.u, st.rho, st.m, sim.nlist, ("viscous",)).dudt
    ex = -2 * sim.setup.nu * k * k * st.u
    assert (visc * ex).sum() / (ex * ex).sum() == pytest.approx(1.0, abs=0.02)
    pres = sim.scheme.rhs(st.x, st.u, st.rho, st.m, sim.nlist, ("pressure",)).dudt
    gp = 0.5 * k * np.vstack([np.sin(2 * k * st.x[0]), np.sin(2 * k * st.x[1])]) / st.rho
    # projection only: pointwise, the symmetric (p_i + p_j) form carries the zeroth-order
    # error p_i sum_j grad W V_j of a disordered set, which is large but has no TG component
    assert (pres * gp).sum() / (gp * gp).sum() == pytest.approx(1.0, abs=0.02)
