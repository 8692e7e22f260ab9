import math

import numpy as np
import pytest
from scipy import integrate

from lesph import kernels


@pytest.mark.parametrize("dim", [2, 3])
def test_normalisation(dim):
    h = 0.7
    a = kernels.kernel_norm(dim, h)
    W = lambda r: kernels.wendland_c2_W(r, h, a)
    area = 2 * math.pi if dim == 2 else 4 * math.pi
    val, _ = integrate.quad(lambda r: W(r) * area * r ** (dim - 1), 0, 2 * h, epsabs=1e-14)
    assert val == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_gradient_matches_derivative_and_points_to_j(dim):
    h = 0.5
    a = kernels.kernel_norm(dim, h)
    for r in np.linspace(0.01, 1.99 * h, 37):
        eps = 1e-6
        dWdr = (kernels.wendland_c2_W(r + eps, h, a) - kernels.wendland_c2_W(r - eps, h, a)) / (2 * eps)
        F = kernels.wendland_c2_F(r, h, a)
        assert F * r == pytest.approx(dWdr, rel=1e-7, abs=1e-12)
        assert F < 0  # grad_i W_ij = F x_ij points from i towards j


@pytest.mark.parametrize("dim", [2, 3])
def test_compact_support(dim):
    h = 1.0
    a = kernels.kernel_norm(dim, h)
    assert kernels.wendland_c2_W(2.0, h, a) == 0.0
    assert kernels.wendland_c2_W(2.5, h, a) == 0.0
    assert kernels.wendland_c2_F(2.0, h, a) == 0.0
    assert kernels.wendland_c2_W(1.999, h, a) > 0.0


def test_bad_dimension():
    with pytest.raises(ValueError, match="dimension"):
        kernels.kernel_norm(1, 1.0)


def test_resolution_constants_and_projection():
    """h = 2 dx, R = 2h = 4 dx, and x_ji . grad_i W_ij = -F r^2 >= 0 equals the dot product of
    x_ji with grad_i W_ij = F x_ij formed explicitly."""
    assert kernels.smoothing_length(0.01) == pytest.approx(0.02)
    assert kernels.kernel_radius(kernels.smoothing_length(0.01)) == pytest.approx(0.04)
    h = 0.3
    a = kernels.kernel_norm(2, h)
    x_ji = np.array([0.21, -0.17])
    r2 = float(x_ji @ x_ji)
    F = kernels.wendland_c2_F(np.sqrt(r2), h, a)
    gradW = F * (-x_ji)
    assert kernels.x_ji_dot_gradW(F, r2) == pytest.approx(float(x_ji @ gradW), rel=1e-15)
    assert kernels.x_ji_dot_gradW(F, r2) > 0
