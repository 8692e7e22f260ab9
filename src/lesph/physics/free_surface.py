"""Free-surface detection (Marrone et al. 2010, J. Comput. Phys. 229, 3652-3663) and the
boundary correction of the shifting (Sun et al. 2017, Comput. Methods Appl. Mech. Engrg. 315;
Sun et al. 2019, ibid. 348)   [docs/physics.md §11.4].

lambda_i is the smallest eigenvalue of (the symmetric part of) B_i = sum_j x_ji (x) grad_i W_ij
V_j, the matrix whose inverse is the renormalisation L_i: ~1 inside the fluid and next to a
wall (whose particles fill the support), ~0.5 on a flat free surface, ~0 for an isolated
particle.  n_i = -L_i grad Gamma_i / |L_i grad Gamma_i| (grad Gamma_i = sum_j grad_i W_ij V_j)
is the outward normal.
"""

import math

from ._jit import physics

# Marrone et al. 2010, §2.2: lambda <= 0.2 only on the free surface; lambda > 0.75 only inside
LAMBDA_SURFACE = 0.2
LAMBDA_INTERIOR = 0.75
# the spec of the shifting law: no shift below this lambda (the surface layer itself)
LAMBDA_NO_SHIFT = 0.55


@physics
def in_scan_region_ij(r2, n_dot_x_ji, h):
    """Whether neighbour j lies in the umbrella-shaped scan region of particle i [Marrone et al.
    2010, §2.3, Fig. 3]: the disc of radius h centred at T = x_i + h n_i (|x_j - T|^2 < h^2, i.e.
    r^2 < 2 h n_i . x_ji), or the cone of half-angle pi/4 about n_i within sqrt(2) h
    (r < sqrt(2) h and n_i . x_ji > r / sqrt(2)).  x_ji = x_j - x_i, r = |x_ji|."""
    if r2 < 2.0 * h * n_dot_x_ji:
        return True
    return r2 < 2.0 * h * h and n_dot_x_ji > math.sqrt(0.5 * r2)


@physics
def free_surface_flag_i(lam, any_in_scan):
    """1.0 if particle i is on the free surface, else 0.0 [Marrone et al. 2010, §2.2-2.3]:
    lambda_i <= 0.2, or 0.2 < lambda_i <= 0.75 with no neighbour in its scan region."""
    if lam <= LAMBDA_SURFACE:
        return 1.0
    if lam <= LAMBDA_INTERIOR and not any_in_scan:
        return 1.0
    return 0.0


@physics
def shifting_mode_i(lam, surface_in_reach):
    """How much of the shifting velocity du_i a fluid particle keeps [Sun et al. 2017, §3.3;
    Sun et al. 2019; docs/physics.md §11.4]: 0 (none) in the surface layer lambda_i < 0.55,
    1 (the tangential part (I - n_i (x) n_i) du_i only) with a free-surface particle within the
    kernel radius (i itself included), 2 (all of it) elsewhere."""
    if lam < LAMBDA_NO_SHIFT:
        return 0
    if surface_in_reach:
        return 1
    return 2
