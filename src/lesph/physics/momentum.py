"""Momentum-equation pair terms.  Each returns the scalar c_ij of a contribution c_ij grad_i W_ij."""

from ._jit import physics


def monaghan_gingold_K(dim: int) -> float:
    """K = 2(d + 2) of the viscous term (8 in 2D, 10 in 3D)   [docs/physics.md §2.1; Headway
    eq. 18]: with it K sum_j pi_ij grad_i W_ij V_j approximates Laplacian u + 2 grad div u."""
    return 2.0 * (dim + 2)


@physics
def pressure_acceleration_ij(p_i, p_j, rho_i, V_j):
    """-(p_j + p_i)/rho_i V_j: symmetric SPH pressure gradient, -grad p / rho   [docs/physics.md §2.1; Headway eq. 18].

    Contribution to du_i/dt is c_ij grad_i W_ij.  The sum p_j + p_i (not p_j - p_i) makes
    m_i c_ij grad_i W_ij antisymmetric in (i, j), so total momentum is conserved exactly.
    Units of c_ij grad W: m s^-2.
    """
    return -(p_j + p_i) * V_j / rho_i


@physics
def pi_ij(u_ji_dot_x_ji, r2):
    """pi_ij = u_ji . x_ji / |x_ji|^2   [docs/physics.md §2.1; Headway eq. 18]. Units: 1/s."""
    return u_ji_dot_x_ji / r2


@physics
def viscous_acceleration_ij(alpha_ij, pi, rho0, rho_i, K, V_j):
    """(rho0/rho_i) K alpha_ij pi_ij V_j: Monaghan-Gingold viscous term   [docs/physics.md §2.1;
    Headway eq. 18].

    K = 2(d + 2) makes K sum_j alpha pi_ij grad_i W_ij V_j approximate
    alpha (Laplacian u + 2 grad div u) [Colagrossi et al. 2011].  alpha_ij is a kinematic
    viscosity (m^2/s): nu for delta-SPH, nu + harmonic mean of nu^T for the LES schemes.
    Contribution to du_i/dt is c_ij grad_i W_ij; m_i c_ij = rho0 K alpha_ij pi_ij V_i V_j is
    symmetric in (i, j) (pi_ij is), so the pair forces cancel and momentum is conserved.
    """
    return (rho0 / rho_i) * K * alpha_ij * pi * V_j


@physics
def viscous_acceleration_morris_ij(alpha_ij, rho0, rho_i, x_ji_dot_gradW, r2, V_j):
    """(rho0/rho_i) 2 alpha_ij (x_ji . grad_i W_ij / r^2) V_j: Morris viscous term
    [docs/physics.md §2.7; Morris, Fox & Zhu 1997, J. Comput. Phys. 136, without their
    eta^2 = 0.01 h^2].

    The coefficient c_ij of u_ji = u_j - u_i in du_i/dt: 2 sum_j u_ji (x_ji . grad_i W_ij) / r^2
    V_j approximates Laplacian u (the Brookshaw form), alpha_ij as in
    :func:`viscous_acceleration_ij`.  x_ji . grad_i W_ij / r^2 = -W'/r is finite at r -> 0 for
    the Wendland kernel, so no eta^2 is needed.  m_i c_ij = 2 rho0 alpha_ij V_i V_j (x . grad W
    / r^2) is symmetric in (i, j) and u_ji antisymmetric: the pair forces cancel and linear
    momentum is conserved; they lie along u_ji, not x_ji, so angular momentum is not.  Units:
    1/s.
    """
    return (rho0 / rho_i) * 2.0 * alpha_ij * (x_ji_dot_gradW / r2) * V_j


@physics
def shifting_momentum_ij(rho0, rho_i, du_i_dot_gradW, du_j_dot_gradW, V_j):
    """Coefficients (c_j, c_i) of the pair term of div(u (x) du)   [docs/physics.md §2.1;
    Headway eq. 18]

        (rho0/rho_i) [u_j (du_j . grad_i W_ij) + u_i (du_i . grad_i W_ij)] V_j
            = c_j u_j + c_i u_i.

    m_i times the pair term is antisymmetric in (i, j): momentum is conserved.  Units: 1/s.
    """
    f = rho0 / rho_i * V_j
    return f * du_j_dot_gradW, f * du_i_dot_gradW


@physics
def shifting_divergence_correction_ij(rho0, rho_i, du_ji_dot_gradW, V_j):
    """Coefficient c of u_i in the optional term T_i = -(rho0/rho_i) u_i sum_j
    (du_j - du_i) . grad_i W_ij V_j, i.e. -u div(du) of the continuous eq. (9)   [docs/physics.md §2.5].
    Not a pair-antisymmetric term: it does not conserve momentum exactly.  Units: 1/s."""
    return -rho0 / rho_i * du_ji_dot_gradW * V_j
