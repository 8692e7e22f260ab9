"""Energy budget: the power each term of the right-hand side puts into E_K + E_C   [docs/physics.md §7]."""

from ._jit import physics


@physics
def term_power_i(m_i, u_dot_a_i, Vp_over_rho_i, drho_i):
    """Power of a term on particle i in d(E_K + E_C)/dt   [docs/physics.md §7]

        P_i = m_i u_i . a_i + V_i (p_i / rho_i) (d rho_i/dt),

    since E_K = 1/2 sum m |u|^2 and d(m e(rho))/dt = V (p/rho) d rho/dt.  A term X of the scheme
    contributes a_i = sum_j a_ij to du_i/dt and/or sum_j (d rho_i/dt)_ij; sum_i P_i is its
    power P_X.  ``u_dot_a_i`` = u_i . a_i, ``Vp_over_rho_i`` = V_i p_i / rho_i.  Units: W
    (W/m per unit depth in 2D).  P_X < 0 for the dissipative terms (viscous, eddy viscosity,
    density diffusion); the pressure term and the u-part of continuity cancel pairwise.
    """
    return m_i * u_dot_a_i + Vp_over_rho_i * drho_i


@physics
def potential_energy_i(m_i, g_dot_x_i):
    """E_P,i = -m_i g . x_i, the potential energy of particle i in the body force g (per unit
    mass), measured from the origin of the coordinates   [docs/physics.md §11.2].  Since
    dE_P/dt = -sum_i m_i g . dx_i/dt, it changes by -Q_g's power when dx/dt = u.  Units: J (J/m
    per unit depth in 2D)."""
    return -m_i * g_dot_x_i
