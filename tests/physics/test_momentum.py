"""Momentum pair terms: the pair symmetries that make momentum conservation exact."""

import pytest

from lesph.physics.momentum import (monaghan_gingold_K, pi_ij, pressure_acceleration_ij,
                                    shifting_divergence_correction_ij, shifting_momentum_ij,
                                    viscous_acceleration_ij, viscous_acceleration_morris_ij)

# two particles; grad_j W_ji = -grad_i W_ij, so pair forces cancel when m_i c_ij = m_j c_ji
rho_i, rho_j, V_i, V_j, p_i, p_j = 1.01, 0.98, 0.7, 1.3, 0.4, -0.9


def test_pressure_force_pairs_cancel():
    m_i, m_j = rho_i * V_i, rho_j * V_j
    c_ij = pressure_acceleration_ij(p_i, p_j, rho_i, V_j)
    c_ji = pressure_acceleration_ij(p_j, p_i, rho_j, V_i)
    assert m_i * c_ij == pytest.approx(m_j * c_ji, rel=1e-15)       # times -grad W: cancel
    assert c_ij == pytest.approx(-(p_i + p_j) * V_j / rho_i)


def test_viscous_pair_symmetric_and_K():
    assert monaghan_gingold_K(2) == 8.0 and monaghan_gingold_K(3) == 10.0
    pi = pi_ij(0.3, 0.04)
    assert pi == pytest.approx(7.5) and pi_ij(-0.3, 0.04) == -pi      # pi_ji = pi_ij (u, x odd)
    m_i, m_j = rho_i * V_i, rho_j * V_j
    c_ij = viscous_acceleration_ij(0.01, pi, 1.0, rho_i, 8.0, V_j)
    c_ji = viscous_acceleration_ij(0.01, pi, 1.0, rho_j, 8.0, V_i)
    assert m_i * c_ij == pytest.approx(m_j * c_ji, rel=1e-15)


def test_morris_pair_symmetric():
    """m_i c_ij = m_j c_ji and u_ji = -u_ij: the Morris pair forces cancel."""
    m_i, m_j = rho_i * V_i, rho_j * V_j
    xg, r2 = 0.37, 0.04                        # x_ji . grad_i W_ij = x_ij . grad_j W_ji >= 0
    c_ij = viscous_acceleration_morris_ij(0.01, 1.0, rho_i, xg, r2, V_j)
    c_ji = viscous_acceleration_morris_ij(0.01, 1.0, rho_j, xg, r2, V_i)
    assert m_i * c_ij == pytest.approx(m_j * c_ji, rel=1e-15)
    assert c_ij == pytest.approx(2.0 * 0.01 * xg / r2 * V_j / rho_i) and c_ij > 0


def test_shifting_momentum_antisymmetric():
    """m_i [c_j u_j + c_i u_i] grad_i W_ij with du . grad_i W: swapping i, j flips the sign of
    grad W, so m_i (term_ij) + m_j (term_ji) = 0 for any u_i, u_j."""
    m_i, m_j = rho_i * V_i, rho_j * V_j
    dgi, dgj = 0.21, -0.35                     # du_i . grad_i W_ij, du_j . grad_i W_ij
    u_i, u_j = 0.8, -1.7
    cj, ci = shifting_momentum_ij(1.0, rho_i, dgi, dgj, V_j)
    # for the pair (j, i): du . grad_j W_ji = -(du . grad_i W_ij)
    ci2, cj2 = shifting_momentum_ij(1.0, rho_j, -dgj, -dgi, V_i)
    assert m_i * (cj * u_j + ci * u_i) + m_j * (ci2 * u_i + cj2 * u_j) == pytest.approx(0, abs=1e-15)


def test_divergence_correction_is_not_antisymmetric():
    c = shifting_divergence_correction_ij(1.0, rho_i, 0.3, V_j)
    assert c == pytest.approx(-0.3 * V_j / rho_i)
