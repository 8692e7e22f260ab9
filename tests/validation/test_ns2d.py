"""The pseudo-spectral reference solver (validation/spectral/ns2d.py)."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "validation" / "spectral"))
import ns2d  # noqa: E402

from lesph import spectra  # noqa: E402


def test_taylor_green_decays_exactly():
    """Unperturbed 8 x 8 array: E(t) = E(0) exp(-4 nu k0^2 t) (the advection term vanishes)."""
    s = ns2d.initial(64, Re=100.0, eps=0.0)
    E0 = s.energy()
    assert abs(E0 - 0.25) < 1e-14
    s.advance_to(0.05)
    k0 = 8 * np.pi
    assert abs(s.energy() / E0 - np.exp(-4 * s.nu * k0 ** 2 * 0.05)) < 1e-12


def test_advection_term_against_analytic():
    """psi = A sin x cos 2y + B cos 3y on [0, 2 pi)^2: -(u.grad omega) = -12 A B cos x cos 2y
    sin 3y (worked out by hand, spec-independent)."""
    N, A, B = 32, 0.7, -1.3
    s = ns2d.NS2D(N, Re=1.0, L=2 * np.pi)
    x, y = s.grid()
    omega = 5 * A * np.sin(x) * np.cos(2 * y) + 9 * B * np.cos(3 * y)
    w_hat = np.fft.rfft2(omega)
    got = np.fft.irfft2(s.advection(w_hat), (N, N))
    ref = -12 * A * B * np.cos(x) * np.cos(2 * y) * np.sin(3 * y)
    assert np.abs(got - ref).max() < 1e-12 * np.abs(ref).max()


def test_inviscid_invariants_at_rk4_order():
    """nu -> 0: the dealiased Galerkin system conserves energy and enstrophy; IF-RK4 errors fall
    at least as dt^3.8."""
    errs = []
    for dt in (4e-3, 2e-3, 1e-3):
        s = ns2d.initial(32, Re=1e30, eps=1.0, seed=3, cells=2)
        E0, Z0 = s.energy(), s.enstrophy()
        for _ in range(int(round(0.2 / dt))):
            s.step(dt)
        errs.append((abs(s.energy() / E0 - 1), abs(s.enstrophy() / Z0 - 1)))
    errs = np.array(errs)
    orders = np.log2(errs[:-1] / errs[1:])
    assert orders.min() > 3.8, orders
    assert errs[-1].max() < 1e-7


def test_perturbation_energy_and_divergence():
    N = 48
    u = ns2d.perturbation(N, 1e-3, 0.25, seed=1)
    assert abs(0.5 * np.mean((u ** 2).sum(axis=0)) - 2.5e-4) < 1e-15
    k = np.fft.fftfreq(N, 1.0 / N)
    kx, ky = np.meshgrid(k, k, indexing="ij")
    div = kx * np.fft.fft2(u[0]) + ky * np.fft.fft2(u[1])
    assert np.abs(div).max() < 1e-10 * np.abs(np.fft.fft2(u[0])).max()
    # the Taylor-Green modes hold all the energy of the unperturbed array, none of the noise's
    # (its band covers them, but they are 4 of ~700 modes)
    s = ns2d.initial(N, Re=1e4, eps=0.0)
    assert spectra.energy_share_in_modes(s.velocity(), spectra.taylor_green_modes(4)) == \
        pytest.approx(1.0, abs=1e-12)
    assert spectra.energy_share_in_modes(u, spectra.taylor_green_modes(4)) < 0.05
