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


# ---------------------------------------------------------------- subgrid-scale rates
# Each model's eddy viscosity is nu^T = (kappa_m C_S ell)^2 D_m(g): D_m a rate (1/s) built from
# the 3 x 3 velocity gradient g (row-major 9-tuple, g[3a + b] = du_a/dx_b; a 2D gradient is the
# 3D one with a zero third row and column), kappa_m the model's constant relative to
# Smagorinsky's (lesph.schemes.les.SGS_KAPPA2).  docs/physics.md §2.6.

@physics
def _gram(g):
    """The independent entries (00, 11, 22, 01, 02, 12) of g g^T (row Gram matrix) of a 3 x 3
    g: the beta of Vreman's model, and a matrix with the squared singular values of g as
    eigenvalues."""
    return (g[0] * g[0] + g[1] * g[1] + g[2] * g[2], g[3] * g[3] + g[4] * g[4] + g[5] * g[5],
            g[6] * g[6] + g[7] * g[7] + g[8] * g[8], g[0] * g[3] + g[1] * g[4] + g[2] * g[5],
            g[0] * g[6] + g[1] * g[7] + g[2] * g[8], g[3] * g[6] + g[4] * g[7] + g[5] * g[8])


@physics
def wale_rate_i(g):
    """D_w = (S^d:S^d)^(3/2) / ((S:S)^(5/2) + (S^d:S^d)^(5/4)) with S = (g + g^T)/2 and
    S^d = (g^2 + (g^2)^T)/2 - tr(g^2) I/3, the traceless symmetric part of g^2 (0 where both
    vanish)   [Nicoud & Ducros 1999; docs/physics.md §2.6].  Zero for pure shear.
    Units: 1/s."""
    # g2 = g . g
    g2 = (g[0] * g[0] + g[1] * g[3] + g[2] * g[6], g[0] * g[1] + g[1] * g[4] + g[2] * g[7],
          g[0] * g[2] + g[1] * g[5] + g[2] * g[8], g[3] * g[0] + g[4] * g[3] + g[5] * g[6],
          g[3] * g[1] + g[4] * g[4] + g[5] * g[7], g[3] * g[2] + g[4] * g[5] + g[5] * g[8],
          g[6] * g[0] + g[7] * g[3] + g[8] * g[6], g[6] * g[1] + g[7] * g[4] + g[8] * g[7],
          g[6] * g[2] + g[7] * g[5] + g[8] * g[8])
    t3 = (g2[0] + g2[4] + g2[8]) / 3.0
    SdSd = 0.0
    SS = 0.0
    for a in range(3):
        for b in range(3):
            sd = 0.5 * (g2[3 * a + b] + g2[3 * b + a]) - (t3 if a == b else 0.0)
            s = 0.5 * (g[3 * a + b] + g[3 * b + a])
            SdSd += sd * sd
            SS += s * s
    den = SS ** 2.5 + SdSd ** 1.25
    if den <= 0.0:
        return 0.0
    return SdSd ** 1.5 / den


@physics
def vreman_rate_i(g):
    """D_v = sqrt(B_beta / (alpha:alpha)) with alpha_ij = du_j/dx_i, beta = alpha^T alpha
    (beta_ij = sum_m alpha_mi alpha_mj) and B_beta = beta_11 beta_22 - beta_12^2 + beta_11
    beta_33 - beta_13^2 + beta_22 beta_33 - beta_23^2 (0 where alpha = 0)   [Vreman 2004,
    with the filter width taken out into ell; docs/physics.md §2.6].  Zero for
    pure shear.  Units: 1/s."""
    # beta_ij = sum_m alpha_mi alpha_mj = sum_m g_im g_jm
    b00, b11, b22, b01, b02, b12 = _gram(g)
    aa = b00 + b11 + b22
    B = b00 * b11 - b01 * b01 + b00 * b22 - b02 * b02 + b11 * b22 - b12 * b12
    if aa <= 0.0 or B <= 0.0:
        return 0.0
    return math.sqrt(B / aa)


@physics
def sigma_rate_i(g):
    """D_sigma = sigma_3 (sigma_1 - sigma_2)(sigma_2 - sigma_3) / sigma_1^2, sigma_1 >= sigma_2
    >= sigma_3 the singular values of g (sigma_1, sigma_2 the square roots of the two largest
    eigenvalues of g g^T in closed form, Smith 1961; sigma_3 = |det g| / (sigma_1 sigma_2)),
    0 where g = 0   [Nicoud, Baya Toda, Cabrit, Bose & Lee 2011;
    docs/physics.md §2.6].  Zero for any 2D gradient (sigma_3 = 0), pure shear and solid
    rotation.  Units: 1/s."""
    # A = g g^T: the same eigenvalues as g^T g (symmetric, positive semi-definite)
    a00, a11, a22, a01, a02, a12 = _gram(g)
    q = (a00 + a11 + a22) / 3.0
    if q <= 0.0:
        return 0.0
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    p2 = (a00 - q) ** 2 + (a11 - q) ** 2 + (a22 - q) ** 2 + 2.0 * p1
    if p2 <= 1e-30 * q * q:
        return 0.0                       # g^T g = q I: all singular values equal
    p = math.sqrt(p2 / 6.0)
    c00, c11, c22 = (a00 - q) / p, (a11 - q) / p, (a22 - q) / p
    c01, c02, c12 = a01 / p, a02 / p, a12 / p
    r = 0.5 * (c00 * (c11 * c22 - c12 * c12) - c01 * (c01 * c22 - c12 * c02)
               + c02 * (c01 * c12 - c11 * c02))
    r = min(1.0, max(-1.0, r))
    phi = math.acos(r) / 3.0
    l1 = q + 2.0 * p * math.cos(phi)
    l3 = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    l2 = 3.0 * q - l1 - l3
    s1 = math.sqrt(max(l1, 0.0))
    s2 = math.sqrt(max(l2, 0.0))
    if s2 <= 0.0:
        return 0.0                       # rank one: sigma_2 = sigma_3 = 0
    # sigma_3 from sigma_1 sigma_2 sigma_3 = |det g|: the smallest eigenvalue of g^T g in
    # closed form loses the digits its square root needs
    det = (g[0] * (g[4] * g[8] - g[5] * g[7]) - g[1] * (g[3] * g[8] - g[5] * g[6])
           + g[2] * (g[3] * g[7] - g[4] * g[6]))
    s3 = min(abs(det) / (s1 * s2), s2)
    return s3 * (s1 - s2) * (s2 - s3) / (s1 * s1)
