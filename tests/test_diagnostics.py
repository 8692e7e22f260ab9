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


def test_mode_energy_of_a_taylor_green_field_with_known_perturbations():
    """u = U (sin kx cos ky, -cos kx sin ky) + eps (cos(kx + ky), 0) + eta (0, sin 2kx) on a
    lattice (discrete Fourier orthogonality: the quadrature is exact), rho = 2: the modes
    +-(k, k), +-(k, -k) hold 1/2 rho A (U^2/2 + eps^2/2) -- the TG field and the eps part, which
    lies on the wave vector (k, k), not the eta part at (2k, 0) -- while E_K also holds
    1/2 rho A eta^2/2."""
    n, L, U, eps, eta, rho0 = 64, 1.0, 1.5, 0.3, 0.2, 2.0
    x, dx = lattice(n)
    k = 8 * np.pi / L
    u = np.vstack([U * np.sin(k * x[0]) * np.cos(k * x[1]) + eps * np.cos(k * (x[0] + x[1])),
                   -U * np.cos(k * x[0]) * np.sin(k * x[1]) + eta * np.sin(2 * k * x[0])])
    N = x.shape[1]
    rho = np.full(N, rho0)
    m = rho * dx * dx
    d = Diagnostics(BE, 2)
    E = d.mode_energy(x, u, rho, m, None, ((k, k), (k, -k)), L * L)
    want = 0.5 * rho0 * L * L * (U * U / 2 + eps * eps / 2)
    assert abs(E / want - 1) < 1e-13
    E_K = d.summary(u, rho, m, rho0, 10.0)["E_K"]
    assert abs(E_K - want - 0.5 * rho0 * L * L * eta * eta / 2) < 1e-12 * E_K
    # a field with none of its energy in those modes
    assert d.mode_energy(x, u * 0 + np.vstack([eta * np.sin(2 * k * x[0]), 0 * x[0]]), rho, m,
                         None, ((k, k), (k, -k)), L * L) < 1e-28


def test_mode_energy_of_the_3d_taylor_green_start_equals_its_kinetic_energy():
    """u = U (sin kx cos ky cos kz, -cos kx sin ky cos kz, 0): every bit of E_K = rho0 U^2 L^3/8
    is in the eight modes (+-k, +-k, +-k), on a lattice to round-off; wall particles (kind 1)
    count for nothing."""
    from lesph.cases import taylor_green_3d as tg3
    n, U, rho0 = 16, 0.7, 1.3
    dx = 1.0 / n
    g = (np.arange(n) + 0.5) * dx
    x = np.vstack([a.ravel() for a in np.meshgrid(g, g, g, indexing="ij")])
    k = 2 * np.pi
    u = np.vstack([U * np.sin(k * x[0]) * np.cos(k * x[1]) * np.cos(k * x[2]),
                   -U * np.cos(k * x[0]) * np.sin(k * x[1]) * np.cos(k * x[2]),
                   np.zeros(x.shape[1])])
    rho = np.full(x.shape[1], rho0)
    K = tg3.wavevectors({"cells": 2, "L": 1.0})
    d = Diagnostics(BE, 3)
    E = d.mode_energy(x, u, rho, rho * dx ** 3, None, K, 1.0)
    assert abs(E / (rho0 * U * U / 8) - 1) < 1e-13
    # the same particles plus as many wall particles with any velocity: the same energy
    x2, u2 = np.hstack([x, x]), np.hstack([u, 5 * np.ones_like(u)])
    kind = np.r_[np.zeros(x.shape[1], np.int64), np.ones(x.shape[1], np.int64)]
    rho2 = np.r_[rho, rho]
    E2 = d.mode_energy(x2, u2, rho2, rho2 * dx ** 3, kind, K, 1.0)
    assert abs(E2 / E - 1) < 1e-13
