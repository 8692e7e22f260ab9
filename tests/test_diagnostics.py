import numpy as np

from lesph import diagnostics
from lesph.neighbours import NeighbourList
from helpers import disordered, lattice, periodic_box


def test_vorticity_of_linear_shear_exact():
    """u = (gamma y, 0) away from the periodic faces: omega = -gamma to round-off on a
    disordered set with the renormalised gradient."""
    x, dx = disordered(30, amp=0.3, seed=2)
    nl = NeighbourList(periodic_box(), 4 * dx, 0.0)
    nl.build(x)
    gamma = 2.5
    u = np.vstack([gamma * x[1], np.zeros_like(x[1])])
    w = diagnostics.vorticity(x, u, np.full(x.shape[1], dx * dx), nl, 2 * dx)
    inner = np.all((x > 4 * dx) & (x < 1 - 4 * dx), axis=0)
    assert np.abs(w[inner] + gamma).max() < 1e-12


def _tg_enstrophy_error(n, k):
    x, dx = lattice(n)
    u = np.vstack([np.sin(k * x[0]) * np.cos(k * x[1]), -np.cos(k * x[0]) * np.sin(k * x[1])])
    nl = NeighbourList(periodic_box(), 4 * dx, 0.0)
    nl.build(x)
    V = np.full(x.shape[1], dx * dx)
    w = diagnostics.vorticity(x, u, V, nl, 2 * dx)
    return diagnostics.enstrophy(w, V) / (k * k / 2) - 1.0


def test_enstrophy_of_taylor_green_converges_second_order():
    """u = U(sin kx cos ky, -cos kx sin ky), L = 1: omega = 2Uk sin kx sin ky and
    Z = U^2 k^2 / 2.  The kernel smoothing error is O((k dx)^2): measured -5.4 % at 20 and
    -1.4 % at 40 particles per wavelength."""
    k = 4 * np.pi
    e80, e160 = _tg_enstrophy_error(80, k), _tg_enstrophy_error(160, k)
    assert abs(e160) < 0.015
    assert 3.5 < e80 / e160 < 4.5
