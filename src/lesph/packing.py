"""Particle packing in periodic boxes   [Colagrossi, Bouscasse, Antuono, Marrone 2012; spec §7].

From uniformly random positions, particles follow the fictitious damped dynamics

    du_i/dt = -beta grad Gamma_i - zeta u_i,   dx_i/dt = u_i,
    Gamma_i = sum_j W_ij V0 (self included),   grad Gamma_i = sum_j grad_i W_ij V0,

with beta = 2 c_p^2 (p0/rho0 = c_p^2, c_p = 1 in units of the box), zeta = c_p / h (close to
critical damping of the grid-scale mode), dt = 0.1 h / c_p, integrated by a kick-drift
(symplectic Euler) step; the mean velocity is removed every iteration.

Stopping rule: the residual r = max_i h |grad Gamma_i| falls below ``tol`` (default 5e-4) and the
pseudo-kinetic energy per particle below (tol c_p)^2, or ``max_iter`` iterations.  The result
reports the residual, the number of iterations and the spread (standard deviation) of Gamma.

Packed positions are cached on disk per (DIM, L/dx, seed, tol) in ``$LESPH_CACHE`` (default
``~/.cache/lesph/packing``) so that studies do not repack.
"""

from __future__ import annotations

import os
from collections import namedtuple
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numba as nb
import numpy as np

from . import kernels, operators
from .backends import cpu
from .domain import Box
from .io import atomic_write
from .neighbours import NeighbourList
from .physics.packing import packing_force_ij
from .vec import vector_ops

PackIn = operators.inputs("PackIn", "V0", __name__)

TOL = 5e-4          # stop when max_i h |grad Gamma_i| < TOL (and the motion has died out)
MAX_ITER = 10000
PackOut = namedtuple("PackOut", "gamma grad")


@lru_cache(maxsize=None)
def packing_body(DIM):
    v = vector_ops(DIM)
    load, tup, store, zero, disp, dot, scale, axpy = (
        v.load, v.tup, v.store, v.zero, v.disp, v.dot, v.scale, v.axpy)
    W = kernels.wendland_c2_W
    F = kernels.wendland_c2_F

    @cpu.body(f"DIM={DIM}")
    def body(i, P, O):
        x, nbr = P.x, P.nbr
        L, per = tup(P.L), tup(P.per)
        h, alpha, R2, V0 = P.h, P.alpha, P.R2, P.V0
        xi = load(x, i)
        gam = W(0.0, h, alpha) * V0
        g = zero()
        for k in range(P.nnbr[i]):
            j = nbr[i, k]
            x_ji = disp(xi, load(x, j), L, per)
            r2 = dot(x_ji, x_ji)
            if r2 >= R2:
                continue
            r = np.sqrt(r2)
            gam += W(r, h, alpha) * V0
            g = axpy(packing_force_ij(V0), scale(-F(r, h, alpha), x_ji), g)
        O.gamma[i] = gam
        store(O.grad, i, g)

    return body


@dataclass
class Packing:
    x: np.ndarray            # (DIM, n) packed positions
    residual: float          # max_i h |grad Gamma_i|
    gamma_std: float         # standard deviation of Gamma_i
    gamma_mean: float
    iterations: int
    converged: bool


def pack(L_dx: int, dim: int = 2, L: float = 1.0, seed: int = 1, tol: float = TOL,
         max_iter: int = MAX_ITER, h_dx: float = 2.0, progress=None) -> Packing:
    """Pack (L/dx)^dim particles in the periodic box [0, L)^dim."""
    dx = L / L_dx
    h = h_dx * dx
    n = L_dx ** dim
    box = Box((0.0,) * dim, (L,) * dim, (True,) * dim)
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, L, (dim, n))
    u = np.zeros_like(x)
    V0 = dx ** dim
    cp = L                               # fictitious sound speed: one box per unit time
    beta = 2.0 * cp * cp
    zeta = cp / h
    dt = 0.1 * h / cp
    nl = NeighbourList(box, kernels.SUPPORT_Q * h, 1.0 * dx)
    out = PackOut(np.empty(n), np.empty((dim, n)))
    body = packing_body(dim)
    it = 0
    converged = False
    for it in range(1, max_iter + 1):
        if not nl.valid(x):
            order = nl.reorder_and_build(x)
            x = np.ascontiguousarray(x[:, order])
            u = np.ascontiguousarray(u[:, order])
        cpu.launch(body, n, PackIn(*operators.geometry(x, nl, h), V0), out)
        residual, ke = _kick_drift(x, u, out.grad, dt, beta, 1.0 / (1.0 + zeta * dt), h)
        box.wrap(x)
        if residual < tol and ke < (tol * cp) ** 2:
            converged = True
            break
        if progress is not None and it % 200 == 0:
            progress(it, residual)
    if not nl.valid(x):
        nl.build(x)
    cpu.launch(body, n, PackIn(*operators.geometry(x, nl, h), V0), out)
    return Packing(x, h * float(np.sqrt((out.grad ** 2).sum(axis=0)).max()),
                   float(out.gamma.std()), float(out.gamma.mean()), it, converged)


@nb.njit(cache=True)
def _kick_drift(x, u, grad, dt, beta, damp, h):
    """Damped kick u <- (u - dt beta grad Gamma) / (1 + zeta dt), mean velocity removed, drift
    x <- x + dt u.  Returns the residual max h |grad Gamma| and the kinetic energy per particle
    before the kick (of the state that grad Gamma belongs to)."""
    dim, n = x.shape
    res2 = 0.0
    ke = 0.0
    mean = np.zeros(dim)
    for i in range(n):
        g2 = 0.0
        for a in range(dim):
            g2 += grad[a, i] * grad[a, i]
            ke += 0.5 * u[a, i] * u[a, i]
            u[a, i] = (u[a, i] - dt * beta * grad[a, i]) * damp
            mean[a] += u[a, i]
        if g2 > res2:
            res2 = g2
    for a in range(dim):
        mean[a] /= n
    for i in range(n):
        for a in range(dim):
            u[a, i] -= mean[a]
            x[a, i] += dt * u[a, i]
    return h * np.sqrt(res2), ke / n


def cache_dir() -> Path:
    return Path(os.environ.get("LESPH_CACHE", Path.home() / ".cache" / "lesph")) / "packing"


def packed_positions(L_dx: int, dim: int = 2, L: float = 1.0, seed: int = 1,
                     tol: float = TOL, max_iter: int = MAX_ITER) -> tuple[np.ndarray, dict]:
    """Packed positions (cached on disk) and the packing report."""
    key = f"d{dim}_n{L_dx}_s{seed}_t{tol:g}_m{max_iter}"
    path = cache_dir() / f"{key}.npz"
    if path.exists():
        try:
            with np.load(path) as z:
                return z["x"] * L, {k: float(z[k]) for k in ("residual", "gamma_std",
                                                             "gamma_mean", "iterations",
                                                             "converged")}
        except (OSError, KeyError, ValueError):
            pass                          # unreadable cache entry: repack and overwrite
    p = pack(L_dx, dim, 1.0, seed, tol, max_iter)
    report = {"residual": p.residual, "gamma_std": p.gamma_std, "gamma_mean": p.gamma_mean,
              "iterations": float(p.iterations), "converged": float(p.converged)}
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as f:
        np.savez(f, x=p.x, **report)
    return p.x * L, report
