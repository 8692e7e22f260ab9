"""Shepard interpolation at arbitrary points: equal to a brute-force sum over every particle,
a partition of unity, and empty where no particle is near."""

import numpy as np
import pytest

from lesph.interpolate import shepard
from lesph.kernels import kernel_norm, kernel_radius, wendland_c2_W


def brute_force(x, f, V, points, h):
    """sum_j f_j W V_j / sum_j W V_j over all n particles, one point at a time (NumPy)."""
    norm = kernel_norm(x.shape[0], h)
    out = np.empty((f.shape[0], points.shape[1]))
    for k in range(points.shape[1]):
        r = np.linalg.norm(x - points[:, [k]], axis=0)
        w = np.array([wendland_c2_W(ri, h, norm) for ri in r]) * V
        out[:, k] = (f * w).sum(axis=1) / w.sum()
    return out


@pytest.mark.parametrize("dim", [2, 3])
def test_shepard_equals_the_brute_force_sum_over_all_particles(dim):
    """Disordered particles, points anywhere inside (some near the edges of the cloud, whose
    supports are cut): the cell search finds every particle within R (a missed one changes
    the value by far more than round-off)."""
    rng = np.random.default_rng(3)
    n, h = (600, 0.06) if dim == 2 else (1500, 0.12)
    x = rng.random((dim, n))
    f = np.vstack([np.sin(3 * x[0]) + x[-1], x.sum(axis=0) ** 2])
    V = rng.uniform(0.5, 1.5, n) / n
    points = rng.uniform(0.0, 1.0, (dim, 40))
    got, wsum = shepard(x, f, V, points, h)
    assert np.all(wsum > 0)
    np.testing.assert_allclose(got, brute_force(x, f, V, points, h), rtol=1e-12, atol=1e-14)


def test_shepard_reproduces_a_constant_and_is_empty_far_from_the_particles():
    rng = np.random.default_rng(5)
    x = rng.random((2, 300))
    h = 0.05
    points = np.array([[0.5, 0.2, 1.0 + 1.01 * kernel_radius(h)], [0.5, 0.9, 0.5]])
    got, wsum = shepard(x, np.full((1, 300), 2.5), rng.uniform(1, 2, 300), points, h)
    assert np.all(np.abs(got[0, :2] - 2.5) < 1e-14)
    assert wsum[2] == 0.0 and np.isnan(got[0, 2])


def test_shepard_refuses_arrays_that_do_not_fit():
    with pytest.raises(ValueError, match="do not fit"):
        shepard(np.zeros((2, 5)), np.zeros((1, 4)), np.ones(5), np.zeros((2, 1)), 0.1)
