import numpy as np
import pytest

from lesph import spectra


def _grid(Ng):
    g = np.arange(Ng) / Ng
    return np.meshgrid(g, g, indexing="ij")


def test_single_mode_lands_in_its_shell_with_its_energy():
    """u = A cos(2 pi (3x + 4y)), v = 0: |n| = 5, energy A^2/4 all in shell 5."""
    x, y = _grid(64)
    A = 0.7
    u = np.stack([A * np.cos(2 * np.pi * (3 * x + 4 * y)), np.zeros_like(x)])
    E = spectra.energy_spectrum(u)
    assert E[5] == pytest.approx(A * A / 4, rel=1e-12)
    assert np.delete(E, 5).max() < 1e-25
    assert spectra.parseval_residual(u) < 1e-13


def test_nearest_integer_shells():
    """Binning to the nearest integer: |n| = sqrt 2 ~ 1.41 lands in shell 1, sqrt 5 ~ 2.24 in 2."""
    x, y = _grid(32)
    u = np.stack([np.sin(2 * np.pi * (x + y)), np.sin(2 * np.pi * (2 * x + y))])
    E = spectra.energy_spectrum(u)
    assert E[1] == pytest.approx(0.25, rel=1e-12) and E[2] == pytest.approx(0.25, rel=1e-12)


def test_variance_share_above():
    x, y = _grid(64)
    f = np.cos(2 * np.pi * 2 * x) + 0.5 * np.cos(2 * np.pi * 20 * y) + 3.0
    # variances 1/2 and 1/8: the share above |n| = 10 is 0.125 / 0.625 = 0.2
    assert spectra.variance_share_above(f, 10.0) == pytest.approx(0.2, rel=1e-12)


def test_enstrophy_spectrum_of_taylor_green_array():
    """u = sin(k0 x) cos(k0 y), v = -cos sin, k0 = 8 pi: omega = 2 k0 sin sin, so <omega^2>/2 =
    k0^2, all of it in the shell of |n| = 4 sqrt 2 (-> 6); and Z(n) = k^2 E(n) for one shell."""
    Ng = 40
    g = np.arange(Ng) / Ng
    x, y = np.meshgrid(g, g, indexing="ij")
    k0 = 8 * np.pi
    u = np.array([np.sin(k0 * x) * np.cos(k0 * y), -np.cos(k0 * x) * np.sin(k0 * y)])
    Z = spectra.enstrophy_spectrum(u, 1.0)
    E = spectra.energy_spectrum(u)
    assert abs(Z.sum() - k0 ** 2 / 2) < 1e-10 * k0 ** 2
    assert abs(Z[6] - Z.sum()) < 1e-10 * k0 ** 2
    assert abs(Z[6] - 2 * k0 ** 2 * E[6]) < 1e-10 * Z[6]
    share = spectra.energy_share_in_modes(u, spectra.taylor_green_modes(4))
    assert abs(share - 1.0) < 1e-12
    u2 = u + 0.1 * np.array([np.sin(2 * np.pi * y), np.zeros_like(y)])
    # mean energy 0.25 in the array, 0.0025 in the shear mode
    assert abs(spectra.energy_share_in_modes(u2, spectra.taylor_green_modes(4)) - 0.25 / 0.2525) \
        < 1e-12
