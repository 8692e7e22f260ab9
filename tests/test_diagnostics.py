import numpy as np
import pytest

from lesph.diagnostics import Diagnostics
from lesph.domain import Box
from lesph.neighbours import NeighbourList
from helpers import BE, disordered, lattice, periodic_box


def test_vorticity_of_linear_shear_exact():
    """u = (gamma y, 0) away from the periodic faces: omega = -gamma to round-off on a
    disordered set with the renormalised gradient."""
    x, dx = disordered(30, amp=0.3, seed=2)
    nl = NeighbourList(periodic_box(), 4 * dx, 0.0, BE)
    nl.build(x)
    gamma = 2.5
    u = np.vstack([gamma * x[1], np.zeros_like(x[1])])
    w = Diagnostics(BE, 2).vorticity(x, u, np.full(x.shape[1], dx * dx), nl, 2 * dx)
    inner = np.all((x > 4 * dx) & (x < 1 - 4 * dx), axis=0)
    assert np.abs(w[inner] + gamma).max() < 1e-12


def _tg_enstrophy_error(n, k):
    x, dx = lattice(n)
    u = np.vstack([np.sin(k * x[0]) * np.cos(k * x[1]), -np.cos(k * x[0]) * np.sin(k * x[1])])
    nl = NeighbourList(periodic_box(), 4 * dx, 0.0, BE)
    nl.build(x)
    V = np.full(x.shape[1], dx * dx)
    Z = Diagnostics(BE, 2).enstrophy(x, u, np.ones(x.shape[1]), V, nl, 2 * dx)
    return Z / (k * k / 2) - 1.0


def test_enstrophy_of_taylor_green_converges_second_order():
    """u = U(sin kx cos ky, -cos kx sin ky), L = 1: omega = 2Uk sin kx sin ky and
    Z = U^2 k^2 / 2.  The kernel smoothing error is O((k dx)^2): measured -5.4 % at 20 and
    -1.4 % at 40 particles per wavelength."""
    k = 4 * np.pi
    e80, e160 = _tg_enstrophy_error(80, k), _tg_enstrophy_error(160, k)
    assert abs(e160) < 0.015
    assert 3.5 < e80 / e160 < 4.5


def test_summary_sums():
    rng = np.random.default_rng(3)
    u = rng.normal(size=(3, 500))
    m = rng.uniform(0.5, 1.5, 500)
    rho = 1.0 + 0.01 * rng.normal(size=500)
    s = Diagnostics(BE, 3).summary(u, rho, m, 1.0, 10.0)
    e = 100.0 * (np.log(rho) + 1.0 / rho - 1.0)
    assert s["E_K"] == pytest.approx(0.5 * (m * (u * u).sum(axis=0)).sum(), rel=1e-14)
    assert s["E_C"] == pytest.approx((m * e).sum(), rel=1e-12)
    assert [s[k] for k in ("P_x", "P_y", "P_z")] == pytest.approx(list((m * u).sum(axis=1)),
                                                                   rel=1e-12, abs=1e-12)
    assert s["u_max"] == pytest.approx(np.sqrt((u * u).sum(axis=0)).max(), rel=1e-15)
    assert (s["rho_min"], s["rho_max"]) == (rho.min(), rho.max())


def test_health_reports_the_first_bad_particle():
    box = Box((0.0, 0.0), (1.0, 1.0), (True, False))
    d = Diagnostics(BE, 2)
    x = np.full((2, 6), 0.5)
    u = np.zeros((2, 6))
    rho = np.ones(6)
    pid = np.array([15, 14, 13, 12, 11, 10])   # reported by id, not by storage index
    assert d.first_bad_particle(x, u, rho, pid, 1.0, 0.2, box) is None
    x[1, 4] = 1.2                              # outside on the non-periodic axis
    x[1, 0] = -0.1
    i, where, why = d.first_bad_particle(x, u, rho, pid, 1.0, 0.2, box)
    assert (i, why) == (11, "left the domain") and where.tolist() == [0.5, 1.2]
    x[0, 5] = 7.0                              # outside on the periodic axis: not lost
    rho[2], rho[3] = 1.25, 0.7                 # out of band: the largest deviation is named
    i, _, why = d.first_bad_particle(x, u, rho, pid, 1.0, 0.2, box)
    assert i == 12 and "outside rho0 (1 +- 0.2)" in why
    u[0, 1] = np.nan                           # non-finite beats everything
    u[1, 2] = np.inf
    assert d.first_bad_particle(x, u, rho, pid, 1.0, 0.2, box)[0] == 13
