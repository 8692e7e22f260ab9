"""Continuity-equation pair terms."""

from ._jit import physics


@physics
def velocity_divergence_ij(rho_i, u_ji_dot_gradW, V_j):
    """-rho_i (u_j - u_i) . grad_i W_ij V_j: one pair of -rho div(u)   [docs/physics.md §2.1;
    Headway eq. 18, 1st term].

    With delta u = 0 (delta-SPH, delta-LES) this is the whole convective part of d rho_i/dt.
    Units: kg m^-3 s^-1.
    """
    return -rho_i * u_ji_dot_gradW * V_j


@physics
def shifting_mass_flux_ij(rho_i, rho_j, du_i_dot_gradW, du_j_dot_gradW, V_j):
    """(rho_j du_j + rho_i du_i) . grad_i W_ij V_j: one pair of div(rho du)   [docs/physics.md §2.1;
    Headway eq. 18, 2nd term].  Antisymmetric once multiplied by V_i, so sum_i V_i (term) = 0.
    Units: kg m^-3 s^-1."""
    return (rho_j * du_j_dot_gradW + rho_i * du_i_dot_gradW) * V_j
