"""Density diffusion (the delta term of the continuity equation)."""

from ._jit import physics


@physics
def psi_dot_gradW_ij(rho_i, rho_j, gL_i_dot_x_ji, gL_j_dot_x_ji, r2, x_ji_dot_gradW):
    """psi_ij . grad_i W_ij with the renormalised-gradient psi   [Headway eq. 19; spec §2.2]

        psi_ij = [ (rho_j - rho_i) - 1/2 (<grad rho>^L_i + <grad rho>^L_j) . x_ji ] x_ji / |x_ji|^2

    ``gL_i_dot_x_ji = <grad rho>^L_i . x_ji``.  psi_ij is symmetric in (i, j) and the gradient
    correction makes it vanish for a linear density field.  Units: kg m^-3 / m^2 * (grad W units).
    """
    return ((rho_j - rho_i) - 0.5 * (gL_i_dot_x_ji + gL_j_dot_x_ji)) * x_ji_dot_gradW / r2


@physics
def delta_sph_diffusion_ij(delta, h, c0, psi_dot_gradW, V_j):
    """delta h c0 psi^dSPH_ij . grad_i W_ij V_j with psi^dSPH = 2 psi   [spec §4; Antuono 2010/2012]

    The standard delta-SPH term D_i = delta h c0 sum_j psi^dSPH_ij . grad_i W_ij V_j, delta = 0.1;
    the factor 2 of psi^dSPH relative to the seed's psi (eq. 19) is written here.
    Antisymmetric in (i, j) once multiplied by V_i, so sum_i V_i D_i = 0.  Units: kg m^-3 s^-1.
    """
    return 2.0 * delta * h * c0 * psi_dot_gradW * V_j


@physics
def les_density_diffusion_ij(delta_ij, psi_dot_gradW, V_j):
    """delta_ij psi_ij . grad_i W_ij V_j with delta_ij the harmonic mean of nu^delta
    [Headway eqs. 18, 21].  No external delta and no factor 2 (seed eq. 19).
    Antisymmetric once multiplied by V_i.  Units: kg m^-3 s^-1."""
    return delta_ij * psi_dot_gradW * V_j
