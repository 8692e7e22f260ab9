"""Three-dimensional Taylor-Green vortex in a triply periodic cube   [Brachet et al. 1983].

n x n x n vortex cells of side L/n (n = 2: the classic vortex of the [0, 2 pi]^3 box), k = pi n / L::

    u = U sin(kx) cos(ky) cos(kz),   v = -U cos(kx) sin(ky) cos(kz),   w = 0,
    p = (rho0 U^2 / 16) [cos(2kx) + cos(2ky)] [cos(2kz) + 2],   rho = rho0 + p / c0^2.

Unlike its 2D counterpart this is not a steady solution: vortex stretching makes it turbulent
(the classic transition benchmark).  What is exact is the start: every velocity component is
an eigenfunction of the Laplacian with eigenvalue -3k^2 and the nonlinear and pressure terms
do no net work, so the kinetic energy E_K = rho0 U^2 L^3 / 8 decays at t = 0 at the rate

    dE_K/dt (0) = -6 nu k^2 E_K(0).

Particles start on a Cartesian lattice (optionally perturbed), c0 = U / Ma, m_i = rho_i(0) dx^3.
This is the 3D case of the benchmarks (``lesph bench --dim 3``).
"""

from __future__ import annotations

import numpy as np

from ..config import Param
from ..domain import Box
from ..kernels import smoothing_length
from ..particles import Particles
from ..schemes.base import Setup
from . import taylor_green

NAME = "taylor_green_3d"
DOC = "3D Taylor-Green vortex, triply periodic cube, lattice start"

PARAMS = {k: p for k, p in taylor_green.PARAMS.items() if k != "start"} | {
    "L_dx": Param(int, 32, "resolution L / dx (particles per side; N = L_dx^3)", lo=1, hi=1000),
}

DEFAULTS = {
    "time": {"t_end": 1.0},
    "output": {"snapshot_every": 0.1, "checkpoint_every": 0.5},
}


def check(params: dict, run: dict, name: str = NAME) -> None:
    taylor_green.check({**params, "start": "lattice"}, run, name)


def setup(params: dict) -> Setup:
    L, U = params["L"], params["U"]
    dx = L / params["L_dx"]
    return Setup(dim=3, box=Box((0.0, 0.0, 0.0), (L, L, L), (True, True, True)), dx=dx,
                 h=smoothing_length(dx), rho0=params["rho0"], c0=U / params["Ma"],
                 nu=U * L / params["Re"], U=U)


wavenumber = taylor_green.wavenumber


def initial(params: dict, setup: Setup, x: np.ndarray):
    """(u (3, n), p (n,)) of the initial field at positions x."""
    k = wavenumber(params)
    U, rho0 = params["U"], setup.rho0
    sx, cx = np.sin(k * x[0]), np.cos(k * x[0])
    sy, cy = np.sin(k * x[1]), np.cos(k * x[1])
    cz = np.cos(k * x[2])
    u = np.vstack([U * sx * cy * cz, -U * cx * sy * cz, np.zeros(x.shape[1])])
    p = (rho0 * U * U / 16.0) * (np.cos(2 * k * x[0]) + np.cos(2 * k * x[1])) \
        * (np.cos(2 * k * x[2]) + 2.0)
    return u, p


def wavevectors(params: dict) -> tuple[tuple[float, ...], ...]:
    """The wave vectors of the initial field, one of each +- pair: (k, +-k, +-k)."""
    k = wavenumber(params)
    return tuple((k, sy * k, sz * k) for sy in (1, -1) for sz in (1, -1))


def probes(params: dict, setup: Setup) -> dict:
    """``E_TG``: the kinetic energy held by the initial modes (J; E_K at t = 0, falling below
    it as vortex stretching moves energy to other modes) [docs/physics.md §9.4]."""
    return {"E_TG": ("modes", wavevectors(params))}


def initial_kinetic_energy(params: dict, setup: Setup) -> float:
    """E_K(0) = rho0 U^2 L^3 / 8 (the mean of |u|^2 is U^2 / 4)."""
    return setup.rho0 * params["U"] ** 2 * params["L"] ** 3 / 8.0


def initial_decay_rate(params: dict, setup: Setup) -> float:
    """dE_K/dt at t = 0: -6 nu k^2 E_K(0) (W, negative)."""
    k = wavenumber(params)
    return -6.0 * setup.nu * k * k * initial_kinetic_energy(params, setup)


def particles(params: dict, setup: Setup) -> Particles:
    x = taylor_green.perturbed_lattice(params, setup, 3)
    u, p = initial(params, setup, x)
    rho = setup.rho0 + p / setup.c0 ** 2
    m = rho * setup.dx ** 3
    return Particles(x, u, rho, m, np.arange(x.shape[1]))
