"""Continuity and density-diffusion pair terms: volume conservation, psi symmetry and its
vanishing on linear densities."""

import numpy as np
import pytest

from lesph.physics.continuity import shifting_mass_flux_ij, velocity_divergence_ij
from lesph.physics.density_diffusion import (delta_sph_coefficient, density_diffusion_ij,
                                             hydrostatic_density_difference_ji,
                                             psi_dot_gradW_ij)


def test_mass_flux_conserves_volume_weighted_density():
    """V_i (flux_ij) + V_j (flux_ji) = 0 with du . grad_j W_ji = -du . grad_i W_ij."""
    V_i, V_j, rho_i, rho_j = 0.7, 1.3, 1.01, 0.98
    a, b = 0.4, -0.25                          # du_i . grad_i W_ij, du_j . grad_i W_ij
    f_ij = shifting_mass_flux_ij(rho_i, rho_j, a, b, V_j)
    f_ji = shifting_mass_flux_ij(rho_j, rho_i, -b, -a, V_i)
    assert V_i * f_ij + V_j * f_ji == pytest.approx(0.0, abs=1e-15)
    assert velocity_divergence_ij(1.2, 0.5, 0.3) == pytest.approx(-0.18)


def test_psi_symmetric_and_zero_for_linear_density():
    rng = np.random.default_rng(0)
    g = np.array([0.3, -1.1])                  # grad rho of a linear field
    for _ in range(5):
        x_ji = rng.normal(size=2)
        r2 = float(x_ji @ x_ji)
        rho_i = 1.0
        rho_j = rho_i + float(g @ x_ji)
        xg = 2.7                               # x_ji . grad_i W_ij (any value)
        # zero to the round-off of rho_j - rho_i (|g . x_ji| ~ 1): 1e-14 relative
        assert abs(psi_dot_gradW_ij(rho_i, rho_j, g @ x_ji, g @ x_ji, 0.0, r2, xg)) < 1e-14 * xg / r2
        # symmetry: psi_ji . grad_j W_ji = psi_ij . grad_i W_ij (x_ij . grad_j W_ji = xg)
        gi, gj = rng.normal(size=2), rng.normal(size=2)
        a = psi_dot_gradW_ij(rho_i, 1.3, gi @ x_ji, gj @ x_ji, 0.0, r2, xg)
        b = psi_dot_gradW_ij(1.3, rho_i, gj @ -x_ji, gi @ -x_ji, 0.0, r2, xg)
        assert a == pytest.approx(-b, rel=1e-14)          # psi flips with rho_j - rho_i


def test_diffusion_coefficients():
    assert delta_sph_coefficient(0.1, 0.02, 10.0) == pytest.approx(0.04)
    assert density_diffusion_ij(0.5, 2.0, 0.25) == pytest.approx(0.25)


def test_hydrostatic_correction_removes_the_hydrostatic_state_from_psi_mc():
    """psi^MC less drho^H vanishes on rho = rho0 + rho0 g . x / c0^2 (the hydrostatic state of
    the linear EOS) and flips sign with the pair, as psi does; without it psi^MC does not."""
    rho0, c0, g = 1000.0, 20.0, np.array([0.0, -9.81])
    rng = np.random.default_rng(1)
    for _ in range(5):
        x_i, x_j = rng.uniform(0, 0.05, size=(2, 2))
        rho_i, rho_j = (rho0 + rho0 * float(g @ x) / c0 ** 2 for x in (x_i, x_j))
        x_ji = x_j - x_i
        r2 = float(x_ji @ x_ji)
        H_ji = hydrostatic_density_difference_ji(rho0, c0, float(g @ x_ji))
        H_ij = hydrostatic_density_difference_ji(rho0, c0, float(g @ -x_ji))
        assert H_ij == -H_ji
        a = psi_dot_gradW_ij(rho_i, rho_j, 0.0, 0.0, H_ji, r2, 1.0)
        raw = psi_dot_gradW_ij(rho_i, rho_j, 0.0, 0.0, 0.0, r2, 1.0)
        assert abs(a) < 1e-10 * abs(raw)       # round-off of rho_j - rho_i ~ 1e3 (1e-16 rel)
        assert psi_dot_gradW_ij(rho_j, rho_i, 0.0, 0.0, H_ij, r2, 1.0) == pytest.approx(-a,
                                                                                      abs=1e-9)
