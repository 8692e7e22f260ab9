import numpy as np
import pytest

from lesph.domain import Box
from lesph.mls import grid_nodes, mls_to_grid
from helpers import disordered, periodic_box


def test_linear_field_reproduced_exactly_on_open_box():
    """Linear basis: f = a + b.x is reproduced to round-off at every node whose support is
    inside a non-periodic box."""
    x, dx = disordered(40, amp=0.4, seed=5)
    box = Box((0.0, 0.0), (1.0, 1.0), (False, False))
    V = np.full(x.shape[1], dx * dx) * np.random.default_rng(1).uniform(0.7, 1.3, x.shape[1])
    f = np.vstack([1.5 + 2.0 * x[0] - 3.0 * x[1], -x[1]])
    g = mls_to_grid(x, V, f, box, 40, 4 * dx)
    gx, gy = np.meshgrid(*grid_nodes(box, 40), indexing="ij")
    exact = np.stack([1.5 + 2.0 * gx - 3.0 * gy, -gy])
    inner = (gx > 4 * dx) & (gx < 1 - 4 * dx) & (gy > 4 * dx) & (gy < 1 - 4 * dx)
    assert np.abs(g[:, inner] - exact[:, inner]).max() < 1e-12


def _mode_error(n):
    x, dx = disordered(n, amp=0.3, seed=7)
    V = np.full(x.shape[1], dx * dx)
    g = mls_to_grid(x, V, np.sin(2 * np.pi * (x[0] + 2 * x[1])), periodic_box(), n, 4 * dx)
    gx, gy = np.meshgrid(*grid_nodes(periodic_box(), n), indexing="ij")
    return np.abs(g - np.sin(2 * np.pi * (gx + 2 * gy))).max()


def test_periodic_mode_second_order_and_axis_order():
    """A periodic field sin(2 pi (x + 2y)) (not symmetric in x, y: a swapped axis fails) comes
    back on the periodic grid [ix, iy]; the Gaussian smoothing error is second order in dx:
    measured 1.7 % at 36 and 0.45 % at 72 particles per wavelength."""
    e80, e160 = _mode_error(80), _mode_error(160)
    assert e160 < 0.006
    assert 3.0 < e80 / e160 < 5.0


def test_empty_region_is_nan_not_filled():
    x, dx = disordered(20, amp=0.2, seed=1)
    keep = x[0] < 0.5
    g = mls_to_grid(x[:, keep], np.full(keep.sum(), dx * dx), x[0, keep], periodic_box(), 20,
                    2 * dx)
    assert np.isnan(g[14, :]).all() and np.isfinite(g[4, :]).all()


def test_bad_input_named():
    x, dx = disordered(10)
    with pytest.raises(ValueError, match="volumes"):
        mls_to_grid(x, np.ones(3), x[0], periodic_box(), 10, 4 * dx)
