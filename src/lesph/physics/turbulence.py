"""LES closures: strain rate, Smagorinsky eddy viscosity, pair coefficients."""

import math

from ._jit import physics


@physics
def strain_rate_norm_i(D):
    """||D|| = sqrt(2 D:D) of the strain-rate tensor D = (G + G^T)/2 (row-major tuple of
    length d^2, G[a*d + b] = du_a/dx_b)   [docs/physics.md §2.3; Headway eq. 16].  The SPS
    model's |S| is the same norm of its S   [§5.1].  Units: 1/s."""
    s = 0.0
    for k in range(len(D)):
        s += D[k] * D[k]
    return math.sqrt(2.0 * s)


@physics
def smagorinsky_viscosity(C, ell, D_norm):
    """nu = (C ell)^2 ||D||: the eddy viscosity of every closure in lesph   [docs/physics.md §2.3],
    of a particle (||D_i||) or of a pair (the harmonic mean of ||D||_i, ||D||_j, §2.1):
    nu^T with (C_S, ell = R) [Headway eq. 16], nu^delta with (C_delta, ell = R) [Headway eq. 21],
    and the SPS nu_t with (C_s, Delta) [Dalrymple & Rogers 2006].  Units: m^2/s."""
    return (C * ell) * (C * ell) * D_norm


@physics
def harmonic_mean_ij(a, b):
    """2 a b / (a + b), and 0 when a + b = 0   [docs/physics.md §2.1; Headway eqs. 18, 21]: the
    pair coefficients alpha_ij (of nu^T) and delta_ij (of nu^delta); symmetric in (i, j)."""
    s = a + b
    if s <= 0.0:
        return 0.0
    return 2.0 * a * b / s
