"""Density diffusion: the delta term of the continuity equation."""

from ._jit import physics


@physics
def psi_dot_gradW_ij(rho_i, rho_j, gL_i_dot_x_ji, gL_j_dot_x_ji, drho_H_ji, r2, x_ji_dot_gradW):
    """psi_ij . grad_i W_ij   [docs/physics.md §2.2; Headway eq. 19; §11.3]

        psi_ij = [ (rho_j - rho_i) - 1/2 (<grad rho>^L_i + <grad rho>^L_j) . x_ji
                   - drho^H_ji ] x_ji / |x_ji|^2

    ``gL_i_dot_x_ji = <grad rho>^L_i . x_ji``.  psi_ij is symmetric in (i, j) and the gradient
    correction makes it vanish for a linear density field.  With both corrections zero it is the
    Molteni-Colagrossi psi^MC = (rho_j - rho_i) x_ji / |x_ji|^2 of delta-LES-SPH [§3];
    ``drho_H_ji`` (:func:`hydrostatic_density_difference_ji`, 0 without gravity) removes from
    psi^MC the hydrostatic density difference, which it would otherwise diffuse.  It is 0 with
    the gradient correction, which already removes every linear part, hydrostatic included.
    Units: kg m^-3 times those of grad W.
    """
    return ((rho_j - rho_i) - 0.5 * (gL_i_dot_x_ji + gL_j_dot_x_ji) - drho_H_ji) \
        * x_ji_dot_gradW / r2


@physics
def hydrostatic_density_difference_ji(rho0, c0, g_dot_x_ji):
    """drho^H_ji = rho0 (g . x_ji) / c0^2: the difference rho_j - rho_i of the hydrostatic
    state p = p_0 + rho0 g . x, rho = rho0 + p / c0^2, between particles j and i (x_ji = x_j -
    x_i; g the body force per unit mass, (0, -g) for gravity along -y)   [Antuono et al. 2012,
    Comput. Phys. Commun. 183, eq. 19; docs/physics.md §11.3].  Units: kg/m^3."""
    return rho0 * g_dot_x_ji / (c0 * c0)


@physics
def density_diffusion_ij(delta_ij, psi_dot_gradW, V_j):
    """delta_ij psi_ij . grad_i W_ij V_j: one pair of the diffusive term of the continuity
    equation   [docs/physics.md §2.2; Headway eq. 18, 3rd term].  delta_ij is the harmonic mean of
    nu^delta in the LES schemes [Headway eq. 21] and the constant of :func:`delta_sph_coefficient`
    in delta-SPH.  Antisymmetric in (i, j) once multiplied by V_i, so sum_i V_i (term) = 0.
    Units: kg m^-3 s^-1."""
    return delta_ij * psi_dot_gradW * V_j


def delta_sph_coefficient(delta, h, c0):
    """delta_ij = 2 delta h c0 of the delta-SPH diffusive term   [docs/physics.md §4; Antuono
    et al. 2010, 2012]: the standard D_i = delta h c0 sum_j psi^dSPH_ij . grad_i W_ij V_j has
    psi^dSPH = 2 psi (the factor 2 relative to the seed's psi, eq. 19, is written here).
    Units: m^2/s."""
    return 2.0 * delta * h * c0
