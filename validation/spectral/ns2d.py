"""Pseudo-spectral 2D incompressible Navier-Stokes in vorticity form: the reference for the
decaying-turbulence study (issue 4, item 6).

    d omega/dt + u . grad omega = nu lap omega,   u = (d psi/dy, -d psi/dx),   lap psi = -omega

on [0, L)^2, periodic; Fourier-Galerkin with 2/3-rule dealiasing (modes with |n_x| or |n_y| >
N/3 are zero), the viscous term integrated exactly (integrating factor exp(-nu k^2 t)), the
advection term with classical RK4 (IF-RK4), dt = C L/(N max|u|) with C = 0.5 by default, adapted
every step and shortened to land on the output times.

Initial field: the seed's 8 x 8 Taylor-Green array u = U sin(k0 x) cos(k0 y), v = -U cos(k0 x)
sin(k0 y), k0 = 8 pi/L, plus a perturbation (``perturbation``): a random-phase, divergence-free
velocity field whose energy is spread uniformly over the modes 1 <= |n| <= n_max (n_max = N/3,
all the resolved modes), scaled to a total energy eps * E_TG.  Without it (eps = 0) the array is
an exact solution whose energy decays as exp(-4 nu k0^2 t) and never becomes turbulent.

Units: L = 1, U = 1 by default (t in L/U), nu = U L / Re.
"""

from __future__ import annotations

import numpy as np


class NS2D:
    def __init__(self, N: int, Re: float, L: float = 1.0, U: float = 1.0, cfl: float = 0.5):
        if N % 2:
            raise ValueError(f"N = {N}: an even grid size is expected")
        self.N, self.L, self.U, self.nu, self.cfl = N, L, U, U * L / Re, cfl
        n = np.fft.fftfreq(N, 1.0 / N)
        nr = np.fft.rfftfreq(N, 1.0 / N)
        self.nx, self.ny = np.meshgrid(n, nr, indexing="ij")        # rfft2 layout (N, N/2+1)
        self.kx, self.ky = 2 * np.pi / L * self.nx, 2 * np.pi / L * self.ny
        self.k2 = self.kx ** 2 + self.ky ** 2
        self.inv_k2 = np.where(self.k2 > 0, 1.0 / np.where(self.k2 > 0, self.k2, 1.0), 0.0)
        # 2/3 rule: keep |n_x|, |n_y| < N/3
        self.mask = (np.abs(self.nx) < N / 3) & (np.abs(self.ny) < N / 3)
        self.t = 0.0
        self.w_hat = np.zeros_like(self.k2, dtype=complex)

    # ------------------------------------------------------------------ fields
    def grid(self) -> np.ndarray:
        """Node coordinates x_i = i L / N (no duplicated periodic endpoint), shape (2, N, N)."""
        g = np.arange(self.N) * self.L / self.N
        return np.array(np.meshgrid(g, g, indexing="ij"))

    def set_velocity(self, u: np.ndarray) -> None:
        """Vorticity from a gridded velocity (2, N, N) (its divergent part is dropped)."""
        uh, vh = np.fft.rfft2(u[0]), np.fft.rfft2(u[1])
        self.w_hat = (1j * self.kx * vh - 1j * self.ky * uh) * self.mask

    def velocity_hat(self, w_hat=None):
        w_hat = self.w_hat if w_hat is None else w_hat
        psi = w_hat * self.inv_k2
        return 1j * self.ky * psi, -1j * self.kx * psi

    def velocity(self) -> np.ndarray:
        uh, vh = self.velocity_hat()
        s = (self.N, self.N)
        return np.array([np.fft.irfft2(uh, s), np.fft.irfft2(vh, s)])

    def vorticity(self) -> np.ndarray:
        return np.fft.irfft2(self.w_hat, (self.N, self.N))

    def energy(self) -> float:
        """Mean kinetic energy per unit mass <|u|^2>/2 (m^2/s^2)."""
        return 0.5 * float(np.mean((self.velocity() ** 2).sum(axis=0)))

    def enstrophy(self) -> float:
        """<omega^2>/2 (1/s^2)."""
        return 0.5 * float(np.mean(self.vorticity() ** 2))

    # ------------------------------------------------------------------ dynamics
    def advection(self, w_hat):
        """-(u . grad omega)^, dealiased."""
        s = (self.N, self.N)
        uh, vh = self.velocity_hat(w_hat)
        u, v = np.fft.irfft2(uh, s), np.fft.irfft2(vh, s)
        wx = np.fft.irfft2(1j * self.kx * w_hat, s)
        wy = np.fft.irfft2(1j * self.ky * w_hat, s)
        return -np.fft.rfft2(u * wx + v * wy) * self.mask

    def umax(self) -> float:
        u = self.velocity()
        return float(np.sqrt((u ** 2).sum(axis=0)).max())

    def step(self, dt: float) -> None:
        """One IF-RK4 step."""
        Eh = np.exp(-self.nu * self.k2 * dt / 2)
        E = Eh * Eh
        w = self.w_hat
        k1 = self.advection(w)
        k2 = self.advection(Eh * (w + dt / 2 * k1))
        k3 = self.advection(Eh * w + dt / 2 * k2)
        k4 = self.advection(E * w + dt * Eh * k3)
        self.w_hat = E * w + dt / 6 * (E * k1 + 2 * Eh * (k2 + k3) + k4)
        self.t += dt

    def dt_cfl(self) -> float:
        return self.cfl * self.L / (self.N * max(self.umax(), 1e-12 * self.U))

    def advance_to(self, t_target: float) -> int:
        steps = 0
        while self.t < t_target * (1 - 1e-12):
            dt = min(self.dt_cfl(), t_target - self.t)
            self.step(dt)
            steps += 1
        self.t = t_target
        return steps


def taylor_green_velocity(x: np.ndarray, L: float = 1.0, U: float = 1.0, cells: int = 8):
    k0 = np.pi * cells / L
    return np.array([U * np.sin(k0 * x[0]) * np.cos(k0 * x[1]),
                     -U * np.cos(k0 * x[0]) * np.sin(k0 * x[1])])


def perturbation(N: int, eps: float, energy_ref: float, seed: int = 0, L: float = 1.0):
    """Random-phase divergence-free velocity (2, N, N): equal energy in every mode with
    1 <= |n| <= N/3, total mean energy eps * energy_ref."""
    if eps == 0:
        return np.zeros((2, N, N))
    rng = np.random.default_rng(seed)
    n = np.fft.fftfreq(N, 1.0 / N)
    nx, ny = np.meshgrid(n, n, indexing="ij")
    nn = np.sqrt(nx ** 2 + ny ** 2)
    band = (nn >= 1) & (nn <= N / 3)
    # stream function with random phases; |psi^| ~ 1/|n| gives equal energy per mode
    psi_hat = np.where(band, np.exp(2j * np.pi * rng.uniform(size=(N, N))) /
                       np.where(nn > 0, nn, 1.0), 0.0)
    psi = np.real(np.fft.ifft2(psi_hat))
    psi_hat = np.fft.fft2(psi)                 # Hermitian now (real field)
    k = 2 * np.pi / L
    u = np.real(np.fft.ifft2(1j * k * ny * psi_hat))
    v = np.real(np.fft.ifft2(-1j * k * nx * psi_hat))
    e = 0.5 * np.mean(u ** 2 + v ** 2)
    return np.sqrt(eps * energy_ref / e) * np.array([u, v])


def initial(N: int, Re: float, eps: float, seed: int = 0, L: float = 1.0, U: float = 1.0,
            cells: int = 8, cfl: float = 0.5) -> NS2D:
    s = NS2D(N, Re, L, U, cfl)
    u = taylor_green_velocity(s.grid(), L, U, cells)
    e_tg = 0.5 * np.mean((u ** 2).sum(axis=0))
    s.set_velocity(u + perturbation(N, eps, e_tg, seed, L))
    return s
