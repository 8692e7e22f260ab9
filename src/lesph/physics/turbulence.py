"""LES closures of the delta-LES-SPH schemes."""

import math

from ._jit import physics


@physics
def strain_rate_norm_i(G):
    """||D|| = sqrt(2 D:D), D = (G + G^T)/2, from the velocity gradient G (row-major tuple,
    G[a*d + b] = du_a/dx_b, d = 2 or 3)   [Headway eq. 16; spec §2.3].  Units: 1/s."""
    d = 2 if len(G) == 4 else 3
    s = 0.0
    for a in range(d):
        for b in range(d):
            Dab = 0.5 * (G[a * d + b] + G[b * d + a])
            s += Dab * Dab
    return math.sqrt(2.0 * s)


@physics
def smagorinsky_viscosity_i(C, ell, D_norm):
    """nu = (C ell)^2 ||D||: nu^T with C = C_S [Headway eq. 16], nu^delta with C = C_delta
    [Headway eq. 21]; ell = kernel radius R.  Units: m^2/s."""
    return (C * ell) * (C * ell) * D_norm


@physics
def harmonic_mean_ij(a, b):
    """2 a b / (a + b), and 0 when a + b = 0   [Headway eqs. 18, 21]: the pair coefficient
    alpha_ij (of nu^T) and delta_ij (of nu^delta); symmetric in (i, j)."""
    s = a + b
    if s <= 0.0:
        return 0.0
    return 2.0 * a * b / s
