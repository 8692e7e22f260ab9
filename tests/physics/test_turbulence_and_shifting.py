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
