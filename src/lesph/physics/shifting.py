"""Particle shifting (the velocity deviation delta u of the quasi-Lagrangian scheme)."""

from ._jit import physics


@physics
def shifting_weight_ij(W_ij, W_dx, R_pst, n_pst):
    """1 + R_pst (W_ij / W(dx))^n_pst: weight of grad_i W_ij V_j in the shifting sum
    [docs/physics.md §2.4; Headway eq. 24] (R_pst = 0.2, n_pst = 4; the second part is
    Monaghan's anti-clustering term).  n_pst is a compile-time integer, so the power is a few
    multiplications."""
    return 1.0 + R_pst * (W_ij / W_dx) ** n_pst


@physics
def shifting_prefactor(Ma, ell, c0):
    """-Ma ell c0 in  du_hat_i = -Ma ell c0 sum_j [1 + R_pst (W_ij/W(dx))^n_pst] grad_i W_ij V_j
    [docs/physics.md §2.4; Headway eq. 24].  Since grad_i W_ij points towards j, du_hat pushes i away from crowded
    neighbours.  Units: m^2/s (times the sum, 1/m, gives m/s)."""
    return -Ma * ell * c0


@physics
def shifting_clamp_i(du_hat_norm, U_max):
    """Factor f with du_i = f du_hat_i, f = min(|du_hat|, U_max/2) / |du_hat|
    [docs/physics.md §2.4; Headway eq. 23]
    (f = 0 when du_hat = 0)."""
    if du_hat_norm <= 0.0:
        return 0.0
    return min(du_hat_norm, 0.5 * U_max) / du_hat_norm
