import numpy as np
import pytest

from lesph import operators
from lesph.neighbours import NeighbourList
from helpers import BE, disordered, lattice, periodic_box


@pytest.mark.parametrize("dim,n", [(2, 24), (3, 14)])
def test_lattice_moments_identical_everywhere(dim, n):
    """Gamma = sum V W = 1.0012 and B = 0.9992 I for h = 2 dx  [docs/physics.md §1], the same for every
    particle, including those whose support crosses the periodic faces."""
    x, dx = lattice(n, dim=dim)
    h = 2 * dx
    # skin 0.5 dx (the default): no lattice distance sits exactly on the cutoff 4.5 dx, so
    # the neighbour count is free of round-off ties
    nl = NeighbourList(periodic_box(dim=dim), 2 * h, 0.5 * dx, BE)
    nl.build(x)
    V = np.full(x.shape[1], dx ** dim)
    gamma = operators.kernel_sum(BE, x, V, nl, h)
    B = operators.correction_matrix(BE, x, V, nl, h)
    assert np.ptp(gamma) < 1e-13
    assert np.ptp(B, axis=1).max() < 1e-13
    assert len(set(nl.count.tolist())) == 1
    if dim == 2:
        assert gamma[0] == pytest.approx(1.0012, abs=5e-5)
        assert np.allclose(B[:, 0].reshape(2, 2), 0.9992 * np.eye(2), atol=5e-5)
    else:
        assert np.allclose(B[:, 0].reshape(3, 3), B[0, 0] * np.eye(3), atol=1e-14)


@pytest.mark.parametrize("dim,n", [(2, 30), (3, 16)])
def test_renormalised_gradient_of_linear_density_exact(dim, n):
    x, dx = disordered(n, dim=dim, amp=0.4, seed=3)
    h = 2 * dx
    R = 2 * h
    nl = NeighbourList(periodic_box(dim=dim), R, 0.0, BE)
    nl.build(x)
    rng = np.random.default_rng(0)
    V = dx ** dim * rng.uniform(0.8, 1.2, x.shape[1])    # unequal volumes: still exact
    g = np.array([3.0, -2.0, 0.5][:dim])
    f = 1.7 + g @ x
    grad = operators.renormalised_density_gradient(BE, x, V, f, nl, h)
    # a linear field is not periodic: test particles whose support does not cross a face
    inner = np.all((x > R) & (x < 1 - R), axis=0)
    assert inner.sum() > 20
    err = np.abs(grad[:, inner] - g[:, None]).max()
    assert err < 1e-12 * np.abs(g).max() * 10
