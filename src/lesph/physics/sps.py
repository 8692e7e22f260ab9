"""Sub-particle-scale (SPS) LES model of Dalrymple & Rogers 2006   [docs/physics.md §5]."""

from ._jit import physics


@physics
def sps_stress_component_i(S_ab, kronecker_ab, trace_S, nu_t, C_I, Delta, S_norm):
    """tau_ab / rho = 2 nu_t S_ab - (2/3) nu_t S_gg delta_ab - (2/3) C_I Delta^2 |S|^2 delta_ab
    [docs/physics.md §5.1; Dalrymple & Rogers 2006, textbook form without DualSPHysics' extra
    2/3 on the deviatoric part].  Units: m^2/s^2."""
    return (2.0 * nu_t * S_ab
            - kronecker_ab * (2.0 / 3.0) * (nu_t * trace_S + C_I * Delta * Delta * S_norm * S_norm))


@physics
def laminar_viscosity_lo_shao_ij(nu0, m_j, rho_i, rho_j, x_ij_dot_gradW, r2, eta2):
    """Coefficient c of u_ij = u_i - u_j in the Lo & Shao (2002) laminar term
    [docs/physics.md §5.2]

        (nu0 Laplacian u)_i = sum_j m_j 4 nu0 (x_ij . grad_i W_ij) / ((rho_i + rho_j)(r^2 + eta^2)) u_ij,

    eta^2 = 0.01 h^2.  x_ij . grad_i W_ij <= 0, so c <= 0: the term pulls u_i towards u_j.
    Symmetric in (i, j) once multiplied by m_i: momentum is conserved.  Units: 1/s."""
    return 4.0 * nu0 * m_j * x_ij_dot_gradW / ((rho_i + rho_j) * (r2 + eta2))


@physics
def mass_flux_continuity_ij(m_j, u_ij_dot_gradW):
    """m_j u_ij . grad_i W_ij: plain SPH continuity of Dalrymple & Rogers 2006
    [docs/physics.md §5.2].  Units: kg m^-3 s^-1."""
    return m_j * u_ij_dot_gradW


@physics
def shepard_density_i(sum_mW, sum_VW):
    """Shepard-filtered density rho_i = sum_j m_j W_ij / sum_j V_j W_ij (self included)
    [docs/physics.md §5.3; SPHysics densityFilter]."""
    return sum_mW / sum_VW
