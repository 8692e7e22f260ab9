"""Shell-summed spectra of gridded periodic fields   [docs/physics.md §9.3].

Fourier coefficients f^(n) = (1/N_g^d) sum_g f(x_g) exp(-2 pi i n.x_g / L) (numpy's FFT divided by
the node count), integer wavenumber vectors n, shells n - 1/2 <= |n| < n + 1/2 (nearest-integer
binning).  Wavenumber k = 2 pi n / L; a density per unit k is E(k) = E(n) L / (2 pi).
"""

from __future__ import annotations

import numpy as np


def wavenumber_norm(Ng: int, dim: int) -> np.ndarray:
    """|n| on the FFT layout of an Ng^dim grid (integer wavenumbers)."""
    n = np.fft.fftfreq(Ng, 1.0 / Ng)
    grids = np.meshgrid(*([n] * dim), indexing="ij")
    return np.sqrt(sum(g * g for g in grids))


def shell_sum(density: np.ndarray) -> np.ndarray:
    """Sum a spectral density given on the FFT layout over shells: S(n), n = 0 .. Ng/2.
    Modes beyond |n| = Ng/2 + 1/2 (the grid's corners) are not in any shell."""
    Ng, dim = density.shape[0], density.ndim
    shell = np.rint(wavenumber_norm(Ng, dim)).astype(np.int64).ravel()
    S = np.bincount(shell, weights=density.ravel())
    out = np.zeros(Ng // 2 + 1)
    m = min(out.size, S.size)
    out[:m] = S[:m]
    return out


def energy_spectrum(velocity: np.ndarray) -> np.ndarray:
    """E(n) = sum over the shell of 1/2 sum_a |u_a^(n)|^2 for velocity (dim, Ng, ..., Ng); E[0]
    is the mean-flow energy.  Parseval: sum over all modes = mean over the grid of 1/2 |u|^2
    (:func:`parseval_residual`)."""
    return shell_sum(_half_power(velocity))


def _half_power(velocity):
    Ng, dim = velocity.shape[1], velocity.shape[0]
    axes = tuple(range(1, dim + 1))
    uh = np.fft.fftn(velocity, axes=axes) / Ng ** dim
    return 0.5 * (np.abs(uh) ** 2).sum(axis=0)


def parseval_residual(velocity: np.ndarray) -> float:
    """|sum of all modal energies - grid mean of 1/2 |u|^2|, relative to the latter."""
    e_modes = _half_power(velocity).sum()
    e_grid = 0.5 * float(np.mean((velocity ** 2).sum(axis=0)))
    return abs(e_modes - e_grid) / e_grid


def variance_share_above(f: np.ndarray, n_cut: float) -> float:
    """Share of the variance of a gridded periodic scalar f (mean removed) carried by modes with
    |n| > n_cut (integer wavenumbers); used as a pressure-noise figure with n_cut = L/(2R)."""
    fh = np.fft.fftn(f - f.mean())
    power = np.abs(fh) ** 2
    return float(power[wavenumber_norm(f.shape[0], f.ndim) > n_cut].sum() / power.sum())


def enstrophy_spectrum(velocity: np.ndarray, L: float) -> np.ndarray:
    """Z(n) = shell sum of 1/2 |omega^(n)|^2 with omega^ = i k_x v^ - i k_y u^ (2D, k = 2 pi n/L);
    sum_n Z(n) = grid mean of omega^2 / 2.  Units: 1/s^2 for velocity in m/s and L in m."""
    if velocity.shape[0] != 2:
        raise ValueError("enstrophy_spectrum: 2D velocity (2, Ng, Ng) expected")
    Ng = velocity.shape[1]
    k = 2.0 * np.pi / L * np.fft.fftfreq(Ng, 1.0 / Ng)
    kx, ky = np.meshgrid(k, k, indexing="ij")
    uh = np.fft.fft2(velocity[0]) / Ng ** 2
    vh = np.fft.fft2(velocity[1]) / Ng ** 2
    return shell_sum(0.5 * np.abs(1j * kx * vh - 1j * ky * uh) ** 2)


def energy_share_in_modes(velocity: np.ndarray, modes) -> float:
    """Share of the fluctuation energy (mean flow excluded) carried by the integer wavenumber
    vectors ``modes`` (e.g. the four (+-n0, +-n0) of a Taylor-Green array)."""
    half = _half_power(velocity)
    half.flat[0] = 0.0
    Ng = velocity.shape[1]
    idx = tuple(np.array([m[a] % Ng for m in modes]) for a in range(velocity.shape[0]))
    return float(half[idx].sum() / half.sum())


def taylor_green_modes(n0: int) -> list[tuple[int, int]]:
    """The four wavenumber vectors (+-n0, +-n0) of the 2D array u = sin(k0 x) cos(k0 y), ...,
    k0 = 2 pi n0 / L (n0 = 4 for the seed's 8 x 8 cells)."""
    return [(a * n0, b * n0) for a in (1, -1) for b in (1, -1)]
