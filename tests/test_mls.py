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


@pytest.fixture(scope="module")
def packed64():
    from lesph.packing import packed_positions
    return packed_positions(64, dim=2, L=1.0, seed=1)[0]


def _mode_on_packed(x, n, A=0.7, Ng=64):
    """Divergence-free single mode of amplitude A sampled on the particles, MLS-gridded."""
    from lesph import spectra
    ph = 2 * np.pi * (n[0] * x[0] + n[1] * x[1])
    u = A * np.vstack([n[1] * np.cos(ph), -n[0] * np.cos(ph)]) / np.hypot(*n)
    g = mls_to_grid(x, np.full(x.shape[1], 1.0 / x.shape[1]), u, periodic_box(), Ng, 4.0 / Ng)
    E = spectra.energy_spectrum(g)
    shell = int(np.rint(np.hypot(*n)))
    return E, shell, A * A / 4, spectra.parseval_residual(g)


def test_single_mode_on_packed_particles_lands_in_its_shell(packed64):
    """Issue-4 must-show: on packed particles (L/dx = 64) a single Fourier mode's energy lands
    in its shell (leakage < 1e-8) with the analytic value A^2/4 within 1 % at 64 dx per
    wavelength (measured -0.85 %); the shortfall is the Gaussian smoothing, second order in
    k: it grows with |n|^2 (x5 at n = (2, 1), measured -4.2 %); Parseval holds to round-off."""
    E, s, exact, pars = _mode_on_packed(packed64, (1, 0))
    err = E[s] / exact - 1
    print(f"packed 64, n = (1, 0): shell energy error {err:.4f}")
    assert abs(err) < 0.01
    assert (E.sum() - E[s]) / E.sum() < 1e-8
    assert pars < 1e-14
    E2, s2, exact2, _ = _mode_on_packed(packed64, (2, 1))
    err2 = E2[s2] / exact2 - 1
    print(f"packed 64, n = (2, 1): shell energy error {err2:.4f}")
    assert 4.0 < err2 / err < 6.0


def test_linear_field_exact_on_packed_particles(packed64):
    x = packed64
    box = Box((0.0, 0.0), (1.0, 1.0), (False, False))
    f = 0.3 - 1.2 * x[0] + 2.5 * x[1]
    g = mls_to_grid(x, np.full(x.shape[1], 1.0 / x.shape[1]), f, box, 64, 4.0 / 64)
    gx, gy = np.meshgrid(*grid_nodes(box, 64), indexing="ij")
    inner = (gx > 5 / 64) & (gx < 1 - 5 / 64) & (gy > 5 / 64) & (gy < 1 - 5 / 64)
    assert np.abs(g[inner] - (0.3 - 1.2 * gx + 2.5 * gy)[inner]).max() < 1e-12


def test_fill_holes_counts_and_fills_from_neighbours():
    from lesph.mls import fill_holes
    g = np.arange(36.0).reshape(6, 6)
    h = g.copy()
    h[2, 3] = np.nan
    h[0, 0] = np.nan                       # a corner: neighbours across the periodic faces
    f, n = fill_holes(np.stack([h, 2 * h]))
    assert n == 2 and np.isfinite(f).all()
    assert f[0, 2, 3] == np.mean([g[1, 3], g[3, 3], g[2, 2], g[2, 4]])
    assert f[0, 0, 0] == np.mean([g[5, 0], g[1, 0], g[0, 5], g[0, 1]])
    assert np.array_equal(f[1], 2 * f[0])
    assert np.array_equal(f[0][~np.isnan(h)], h[~np.isnan(h)])     # finite nodes untouched
    big = np.full((5, 5), np.nan)
    big[0, 0] = 1.0                        # a wide hole fills in several sweeps
    f2, n2 = fill_holes(big)
    assert n2 == 24 and np.all(f2 == 1.0)
