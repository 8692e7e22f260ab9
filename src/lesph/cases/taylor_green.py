"""Taylor-Green vortex array in a bi-periodic square   [docs/physics.md §10.1].

n x n vortex cells of side L/n (n = 2: the classic single-period vortex; n = 8: the seed's
8 x 8 array), k = pi n / L, F(t) = exp(-2 nu k^2 t)::

    u = U sin(kx) cos(ky) F,   v = -U cos(kx) sin(ky) F,
    p = (rho0 U^2 / 4) [cos(2kx) + cos(2ky)] F^2,   rho = rho0 + p / c0^2,

an exact solution of the incompressible Navier-Stokes equations for any Re = U L / nu, so
max|u| = U F(t) is the reference every run is measured against (:func:`verdict`).
Particles start on a Cartesian lattice (optionally perturbed) or on packed positions
(:mod:`lesph.packing`, cached per (L/dx, seed)); c0 = U / Ma, m_i = rho_i(0) L^2 / N.
Expected run time of the default (n = 2, Re = 100, L/dx = 100, tU/L = 2, ql_delta_les, packed):
21 s on 2 cores, 45 s the first time (kernels compiled, particles packed; both cached on disk).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..config import ConfigError, Param
from ..domain import Box
from ..kernels import kernel_radius, smoothing_length
from ..particles import Particles
from ..case import lattice
from ..schemes.base import Setup
from . import resolution

NAME = "taylor_green"
DOC = "Taylor-Green vortex array, bi-periodic square, packed or lattice start"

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
    # packed: measured in validation/taylor_green/start.md (the lattice start loses up to 4.6 %
    # of max|u| while its particles reorganise; the packed start does not have that transient)
    "start": Param(str, "packed", "initial positions: packed (Colagrossi et al. 2012) or lattice",
                   choices=("packed", "lattice")),
    "perturb": Param(float, 0.0, "random lattice perturbation amplitude, in units of dx "
                     "(lattice start)", lo=0.0, hi=0.5),
    "seed": Param(int, 1, "random seed of the packing or of the lattice perturbation", lo=0),
}

DEFAULTS = {
    "time": {"t_end": 2.0},
    "output": {"snapshot_every": 0.1, "checkpoint_every": 0.5},
}

MACH_LIMIT = 0.1


def min_resolution(skin: float) -> int:
    """The smallest L/dx whose periodic box holds three neighbour cells of side R + skin (skin
    in units of dx)."""
    return int(math.floor(3 * (kernel_radius(smoothing_length(1.0)) + skin))) + 1


def check(params: dict, run: dict, name: str = NAME) -> None:
    """Cross-parameter checks (single values are checked by their Param); ``run`` is the whole
    resolved parameter set; ``name`` is the section named in messages."""
    if params["cells"] % 2:
        raise ConfigError(f"{name}.cells: must be even for a periodic field, got {params['cells']}")
    skin = run["numerics"]["neighbour_skin"]
    min_res = min_resolution(skin)
    if params["L_dx"] < min_res:
        R_dx = kernel_radius(smoothing_length(1.0))
        raise ConfigError(f"{name}.L_dx: must be >= {min_res} with numerics.neighbour_skin = "
                          f"{skin:g} (the periodic box must hold three cells of R + skin = "
                          f"{R_dx + skin:g} dx), got {params['L_dx']}")
    resolution.vortex_cells(name, "L_dx", params["L_dx"], params["cells"])
    if params["Ma"] > MACH_LIMIT:
        msg = (f"{name}.Ma = {params['Ma']:g} exceeds {MACH_LIMIT}: density variations "
               f"(~Ma^2) exceed about 1 %")
        if not params["allow_high_mach"]:
            raise ConfigError(msg + f"; set {name}.allow_high_mach = true to run anyway")
        warnings.warn(msg, stacklevel=2)
    if params["start"] == "packed" and params["perturb"] > 0:
        raise ConfigError(f"{name}.perturb applies to the lattice start only; set "
                          f"{name}.start = \"lattice\" or leave perturb at 0")


def setup(params: dict) -> Setup:
    """Constants of the run (params already validated by :func:`check`)."""
    L, U = params["L"], params["U"]
    dx = L / params["L_dx"]
    return Setup(dim=2, box=Box((0.0, 0.0), (L, L), (True, True)), dx=dx,
                 h=smoothing_length(dx), rho0=params["rho0"], c0=U / params["Ma"],
                 nu=U * L / params["Re"], U=U)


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


def wavevectors(params: dict) -> tuple[tuple[float, ...], ...]:
    """The wave vectors of the initial field, one of each +- pair: (k, k) and (k, -k)."""
    k = wavenumber(params)
    return ((k, k), (k, -k))


def probes(params: dict, setup: Setup) -> dict:
    """``E_TG``: the kinetic energy held by the initial Taylor-Green modes (J/m; equal to E_K
    while the array is intact, below it once energy has left those modes) [docs/physics.md
    §9.4]."""
    return {"E_TG": ("modes", wavevectors(params))}


def exact_umax(params: dict, setup: Setup, t):
    """max |u| = U exp(-2 nu k^2 t) (t a number or an array)."""
    k = wavenumber(params)
    return params["U"] * np.exp(-2.0 * setup.nu * k * k * np.asarray(t, dtype=float))


def perturbed_lattice(params: dict, setup: Setup, dim: int) -> np.ndarray:
    """The lattice of spacing dx, each coordinate moved by a uniform random +- perturb dx
    (seed ``seed``) and wrapped into the box."""
    x = lattice(setup.box.lo, setup.box.hi, setup.dx)
    if params["perturb"] > 0:
        rng = np.random.default_rng(params["seed"])
        x += params["perturb"] * setup.dx * rng.uniform(-1.0, 1.0, size=x.shape)
        setup.box.wrap(x)
    return x


def particles(params: dict, setup: Setup) -> Particles:
    n, L = params["L_dx"], params["L"]
    if params["start"] == "packed":
        from ..packing import TOL, packed_positions
        x, report = packed_positions(n, dim=2, L=L, seed=params["seed"])
        if not report["converged"]:
            warnings.warn(f"the packing of L/dx = {n} (seed {params['seed']}) stopped after "
                          f"{report['iterations']:.0f} iterations at the residual "
                          f"{report['residual']:.2g} (target {TOL:g})", stacklevel=2)
    else:
        x = perturbed_lattice(params, setup, 2)
    u, p = exact(params, setup, x, 0.0)
    rho = setup.rho0 + p / setup.c0 ** 2
    # m_i = rho_i(0) V with the mean volume V = L^2 / N (= dx^2 on the lattice)
    m = rho * L ** 2 / x.shape[1] if params["start"] == "packed" else rho * setup.dx * setup.dx
    return Particles(np.ascontiguousarray(x), u, rho, m, np.arange(x.shape[1]))


def umax_errors(params: dict, setup: Setup, t, u_max) -> np.ndarray:
    """max|u|(t) / (U exp(-2 nu k^2 t)) - 1 of a time series."""
    return np.asarray(u_max, dtype=float) / exact_umax(params, setup, t) - 1.0


def verdict(params: dict, setup: Setup, series: dict) -> str:
    """One line: the measured max|u| error against the exact decay, at the end and at its
    largest magnitude over the run."""
    t, err = np.asarray(series["t"], float), umax_errors(params, setup, series["t"],
                                                         series["u_max"])
    k = int(np.argmax(np.abs(err)))
    T = params["L"] / params["U"]
    return (f"max|u| against the exact Taylor-Green decay U exp(-2 nu k^2 t): "
            f"{err[-1]:+.2%} at tU/L = {t[-1] / T:.3g}; largest {err[k]:+.2%} at "
            f"tU/L = {t[k] / T:.3g}")
