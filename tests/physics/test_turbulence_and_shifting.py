"""LES closures and particle shifting."""

import math

import pytest

from lesph.physics.shifting import shifting_clamp_i, shifting_prefactor, shifting_weight_ij
from lesph.physics.turbulence import harmonic_mean_ij, smagorinsky_viscosity, strain_rate_norm_i


def test_strain_rate_norm():
    # simple shear D = [[0, g/2], [g/2, 0]]: ||D|| = sqrt(2 (2 g^2/4)) = |g|
    assert strain_rate_norm_i((0.0, 1.5, 1.5, 0.0)) == pytest.approx(3.0)
    # 3D pure strain diag(a, -a, 0): sqrt(4 a^2) = 2|a|
    assert strain_rate_norm_i((0.5, 0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 0.0, 0.0)) == pytest.approx(1.0)


def test_smagorinsky_and_harmonic_mean():
    assert smagorinsky_viscosity(0.12, 0.04, 10.0) == pytest.approx((0.12 * 0.04) ** 2 * 10)
    assert harmonic_mean_ij(1.0, 3.0) == pytest.approx(1.5) == harmonic_mean_ij(3.0, 1.0)
    assert harmonic_mean_ij(0.0, 0.0) == 0.0 and harmonic_mean_ij(0.0, 2.0) == 0.0


def test_shifting_law():
    assert shifting_weight_ij(0.5, 1.0, 0.2, 4) == pytest.approx(1.0 + 0.2 * 0.5 ** 4)
    assert shifting_prefactor(0.1, 0.04, 10.0) == pytest.approx(-0.04)
    assert shifting_clamp_i(0.0, 1.0) == 0.0
    assert shifting_clamp_i(0.3, 1.0) == 1.0                  # below U_max/2: unchanged
    assert shifting_clamp_i(2.0, 1.0) * 2.0 == pytest.approx(0.5)     # clamped to U_max/2
    assert math.isfinite(shifting_clamp_i(1e-300, 1.0))


# ---------------------------------------------------------------- subgrid-scale rates
from lesph.physics.turbulence import sigma_rate_i, vreman_rate_i, wale_rate_i  # noqa: E402
from lesph.schemes.les import SGS_KAPPA2  # noqa: E402


def _numpy_rates(g):
    """WALE, Vreman and sigma rates of a 3 x 3 gradient by NumPy (SVD from LAPACK)."""
    import numpy as np
    S = 0.5 * (g + g.T)
    g2 = g @ g
    Sd = 0.5 * (g2 + g2.T) - np.trace(g2) / 3.0 * np.eye(3)
    wale = (Sd * Sd).sum() ** 1.5 / ((S * S).sum() ** 2.5 + (Sd * Sd).sum() ** 1.25)
    beta = g @ g.T                                      # beta = alpha^T alpha, alpha = g^T
    B = sum(beta[p, p] * beta[q, q] - beta[p, q] ** 2 for p, q in ((0, 1), (0, 2), (1, 2)))
    vreman = math.sqrt(max(B, 0.0) / (g * g).sum())
    s = np.linalg.svd(g, compute_uv=False)
    return wale, vreman, s[2] * (s[0] - s[1]) * (s[1] - s[2]) / s[0] ** 2


def test_subgrid_rates_equal_numpy_on_random_gradients():
    """Random 3 x 3 gradients over six decades of magnitude: each rate equal to the NumPy
    evaluation (sigma's singular values by SVD) to 1e-10 relative."""
    import numpy as np
    rng = np.random.default_rng(4)
    for _ in range(3000):
        g = rng.normal(size=(3, 3)) * 10.0 ** rng.uniform(-3, 3)
        got = (wale_rate_i(tuple(g.ravel())), vreman_rate_i(tuple(g.ravel())),
               sigma_rate_i(tuple(g.ravel())))
        for a, b in zip(got, _numpy_rates(g)):
            assert a == pytest.approx(b, rel=1e-10)


def test_subgrid_rates_vanish_where_their_authors_say():
    """Pure shear: all three vanish; solid rotation: sigma (not WALE nor Vreman's); a plane
    flow (zero third row and column): sigma; axisymmetric strain: sigma; g = 0: all."""
    shear = (0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    rotation = (0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    plane = (0.3, 1.1, 0.0, -0.7, -0.3, 0.0, 0.0, 0.0, 0.0)
    axisym = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -2.0)
    zero = (0.0,) * 9
    for f in (wale_rate_i, vreman_rate_i, sigma_rate_i):
        assert f(shear) == 0.0 and f(zero) == 0.0
    assert sigma_rate_i(rotation) == 0.0 and wale_rate_i(rotation) > 0 < vreman_rate_i(rotation)
    assert sigma_rate_i(plane) == 0.0 and sigma_rate_i(axisym) == 0.0
    assert wale_rate_i(plane) > 0 and vreman_rate_i(plane) > 0


def test_kappa_equalises_the_dissipation_on_isotropic_gradients():
    """SGS_KAPPA2: each model's (C_m / C_S)^2 makes its mean dissipation nu^T ||D||^2 over
    isotropic gradients (traceless, independent normal entries) equal to Smagorinsky's, to
    2 % with 60 000 samples."""
    import numpy as np
    rng = np.random.default_rng(11)
    G = rng.normal(size=(60_000, 3, 3))
    G -= np.trace(G, axis1=1, axis2=2)[:, None, None] / 3.0 * np.eye(3)
    S = 0.5 * (G + np.transpose(G, (0, 2, 1)))
    Dn = np.sqrt(2.0 * (S * S).sum(axis=(1, 2)))
    rates = np.array([_numpy_rates(g) for g in G]).T
    ref = np.mean(Dn ** 3)
    for model, r in zip(("wale", "vreman", "sigma"), rates):
        kappa2 = ref / np.mean(r * Dn ** 2)
        assert kappa2 == pytest.approx(SGS_KAPPA2[model], rel=0.02), model
