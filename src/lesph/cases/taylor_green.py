"""Taylor-Green vortex array in a bi-periodic square   [spec §8; validation.md §1(b)].

n x n vortex cells of side L/n (n = 2: the classic single-period vortex; n = 8: the seed's
8 x 8 array), k = pi n / L, F(t) = exp(-2 nu k^2 t)::

    u = U sin(kx) cos(ky) F,   v = -U cos(kx) sin(ky) F,
    p = (rho0 U^2 / 4) [cos(2kx) + cos(2ky)] F^2,   rho = rho0 + p / c0^2,

an exact solution of the incompressible Navier-Stokes equations for any Re = U L / nu.
Particles start on a Cartesian lattice (optionally perturbed), c0 = U / Ma, m_i = rho_i(0) dx^2.
Expected run time of the default (n = 2, Re = 100, L/dx = 100, tU/L = 2): about a minute on 2 cores.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..config import ConfigError, Param
from ..domain import Box
from ..kernels import SUPPORT_Q
from ..particles import Particles
from ..schemes.base import Setup

NAME = "taylor_green"
DOC = "Taylor-Green vortex array, bi-periodic square, lattice start"

H_DX = 2.0  # h = 2 dx, kernel radius R = 4 dx  [spec §1]

PARAMS = {
    "cells": Param(int, 2, "vortex cells per side n (even: 2 = classic vortex, 8 = seed array)",
                   lo=2),
    "Re": Param(float, 100.0, "Reynolds number U L / nu", lo=0.0, lo_open=True),
    "L_dx": Param(int, 100, "resolution L / dx (particles per side)", lo=1, hi=20000),
    "L": Param(float, 1.0, "box side L (m)", lo=1e-6, hi=1e6),
    "U": Param(float, 1.0, "velocity amplitude U (m/s)", lo=1e-6, hi=1e6),
    "rho0": Param(float, 1.0, "reference density (kg/m^3)", lo=0.0, lo_open=True),
    "Ma": Param(float, 0.1, "Mach number U / c0 (c0 = U / Ma)", lo=0.0, lo_open=True),
    "allow_high_mach": Param(bool, False, "allow Ma > 0.1 (density variations > ~1 %)"),
    "perturb": Param(float, 0.0, "random lattice perturbation amplitude, in units of dx", lo=0.0,
                     hi=0.5),
    "seed": Param(int, 1, "random seed of the perturbation", lo=0),
}

DEFAULTS = {
    "time": {"t_end": 2.0},
    "output": {"snapshot_every": 0.1, "checkpoint_every": 0.5},
}

MACH_LIMIT = 0.1


def check(params: dict, run: dict, name: str = NAME) -> None:
    """Cross-parameter checks (single values are checked by their Param); ``run`` is the whole
    resolved parameter set; ``name`` is the section named in messages."""
    if params["cells"] % 2:
        raise ConfigError(f"{name}.cells: must be even for a periodic field, got {params['cells']}")
    skin = run["numerics"]["neighbour_skin"]
    # the periodic box must hold three neighbour cells of side R + skin
    min_res = int(math.floor(3 * (SUPPORT_Q * H_DX + skin))) + 1
    if params["L_dx"] < min_res:
        raise ConfigError(f"{name}.L_dx: must be >= {min_res} with numerics.neighbour_skin = "
                          f"{skin:g} (the periodic box must hold three cells of R + skin = "
                          f"{SUPPORT_Q * H_DX + skin:g} dx), got {params['L_dx']}")
    if params["Ma"] > MACH_LIMIT:
        msg = (f"{name}.Ma = {params['Ma']:g} exceeds {MACH_LIMIT}: density variations "
               f"(~Ma^2) exceed about 1 %")
        if not params["allow_high_mach"]:
            raise ConfigError(msg + f"; set {name}.allow_high_mach = true to run anyway")
        warnings.warn(msg, stacklevel=2)


def setup(params: dict) -> Setup:
    """Constants of the run (params already validated by :func:`check`)."""
    L, U = params["L"], params["U"]
    dx = L / params["L_dx"]
    return Setup(dim=2, box=Box((0.0, 0.0), (L, L), (True, True)), dx=dx, h=H_DX * dx,
                 rho0=params["rho0"], c0=U / params["Ma"], nu=U * L / params["Re"], U=U)


def wavenumber(params: dict) -> float:
    return math.pi * params["cells"] / params["L"]


def exact(params: dict, setup: Setup, x: np.ndarray, t: float):
    """Exact (u (2, n), p (n,)) at positions x and time t."""
    k = wavenumber(params)
    U, rho0 = params["U"], setup.rho0
    F = math.exp(-2.0 * setup.nu * k * k * t)
    sx, cx = np.sin(k * x[0]), np.cos(k * x[0])
    sy, cy = np.sin(k * x[1]), np.cos(k * x[1])
    u = np.vstack([U * sx * cy * F, -U * cx * sy * F])
    p = 0.25 * rho0 * U * U * (np.cos(2 * k * x[0]) + np.cos(2 * k * x[1])) * F * F
    return u, p


def exact_umax(params: dict, setup: Setup, t: float) -> float:
    """max |u| = U exp(-2 nu k^2 t)."""
    k = wavenumber(params)
    return params["U"] * math.exp(-2.0 * setup.nu * k * k * t)


def exact_kinetic_energy(params: dict, setup: Setup, t: float) -> float:
    """E_K = 1/2 rho0 <|u|^2> L^2 = rho0 U^2 L^2 / 4 F^2 (incompressible)."""
    k = wavenumber(params)
    L = params["L"]
    return 0.25 * setup.rho0 * params["U"] ** 2 * L * L * math.exp(-4.0 * setup.nu * k * k * t)


def particles(params: dict, setup: Setup) -> Particles:
    n = params["L_dx"]
    dx = setup.dx
    g = (np.arange(n) + 0.5) * dx
    X, Y = np.meshgrid(g, g, indexing="ij")
    x = np.vstack([X.ravel(), Y.ravel()])
    if params["perturb"] > 0:
        rng = np.random.default_rng(params["seed"])
        x += params["perturb"] * dx * rng.uniform(-1.0, 1.0, size=x.shape)
        setup.box.wrap(x)
    u, p = exact(params, setup, x, 0.0)
    rho = setup.rho0 + p / setup.c0 ** 2
    m = rho * dx * dx
    return Particles(x, u, rho, m, np.arange(x.shape[1]))
