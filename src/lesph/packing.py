"""Particle packing in periodic boxes   [docs/physics.md §8;
Colagrossi, Bouscasse, Antuono, Marrone 2012].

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

from .domain import Box
from .gather import inline, inputs
from .io.atomic import atomic_write
from .kernels import kernel_radius, smoothing_length
from .neighbours import NeighbourList
from .operators import geometry, kernel_sum_pass
from .physics.packing import packing_damping, packing_kick_i
from .vec import vector_ops

PackIn = inputs("PackIn", "V", __name__)
PackOut = namedtuple("PackOut", "gamma grad")

TOL = 5e-4          # stop when max_i h |grad Gamma_i| < TOL (and the motion has died out)
MAX_ITER = 10000


@lru_cache(maxsize=None)
def packing_body(DIM):
    """Gamma_i = sum_j W_ij V0 and grad Gamma_i = sum_j grad_i W_ij V0 (self included)."""
    v = vector_ops(DIM)

    @inline
    def finish(i, acc, P, O):
        gamma, grad, mW = acc
        O.gamma[i] = gamma
        v.store(O.grad, i, grad)

    return kernel_sum_pass(DIM, finish, "packing.kernel_sum", "grad", GRADIENT=True)


@dataclass
class Packing:
    x: np.ndarray            # (DIM, n) packed positions
    residual: float          # max_i h |grad Gamma_i|
    gamma_std: float         # standard deviation of Gamma_i
    gamma_mean: float
    iterations: int
    converged: bool


def pack(L_dx: int, dim: int = 2, L: float = 1.0, seed: int = 1, tol: float = TOL,
         max_iter: int = MAX_ITER, progress=None, backend=None) -> Packing:
    """Pack (L/dx)^dim particles in the periodic box [0, L)^dim.  Packing is pre-processing on
    host arrays: ``backend`` must be a CPU backend (default: one that keeps the process's
    thread count)."""
    if backend is None:
        from .backends import make
        backend = make("cpu", None)
    dx = L / L_dx
    h = smoothing_length(dx)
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
    nl = NeighbourList(box, kernel_radius(h), 1.0 * dx, backend)
    out = PackOut(np.empty(n), np.empty((dim, n)))
    V = np.full(n, V0)
    body = packing_body(dim)
    damping = packing_damping(zeta, dt)
    it = 0
    converged = False
    start = np.arange(n)                 # start[k]: the random start's index of particle k
    for it in range(1, max_iter + 1):
        if not nl.valid(x):
            order = nl.reorder_and_build(x)
            x = backend.permute(x, order)
            u = backend.permute(u, order)
            start = start[order]
        backend.launch(body, n, PackIn(*geometry(x, nl, h), V), out)
        residual, ke = _kick_drift(x, u, out.grad, dt, beta, damping, h)
        box.wrap(x)
        if residual < tol and ke < (tol * cp) ** 2:
            converged = True
            break
        if progress is not None and it % 200 == 0:
            progress(it, residual)
    if not nl.valid(x):
        nl.build(x)
    backend.launch(body, n, PackIn(*geometry(x, nl, h), V), out)
    # returned in the order of the random start, so that which particle comes first (and gets
    # id 0 in a case) does not depend on how the neighbour search numbers its cells
    back = np.empty(n, dtype=np.int64)
    back[start] = np.arange(n)
    return Packing(x[:, back], h * backend.max_norm(out.grad), float(out.gamma.std()),
                   float(out.gamma.mean()), it, converged)


@nb.njit(cache=True)
def _kick_drift(x, u, grad, dt, beta, damping, h):
    """Damped kick (:func:`lesph.physics.packing.packing_kick_i`), mean velocity removed, drift
    x <- x + dt u, on host arrays (a serial loop: the mean is summed in particle order).
    Returns the residual max h |grad Gamma| and the kinetic energy per particle before the kick
    (of the state that grad Gamma belongs to)."""
    dim, n = x.shape
    res2 = 0.0
    ke = 0.0
    mean = np.zeros(dim)
    for i in range(n):
        g2 = 0.0
        for a in range(dim):
            g2 += grad[a, i] * grad[a, i]
            ke += 0.5 * u[a, i] * u[a, i]
            u[a, i] = packing_kick_i(u[a, i], grad[a, i], dt, beta, damping)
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


def cache_path(L_dx: int, dim: int = 2, seed: int = 1, tol: float = TOL,
               max_iter: int = MAX_ITER) -> Path:
    """The cache file of a packing (it exists once the packing has been made).  ``o2``: the
    positions are stored in the order of the random start (earlier files, in the neighbour
    search's cell order, are not read)."""
    return cache_dir() / f"d{dim}_n{L_dx}_s{seed}_t{tol:g}_m{max_iter}_o2.npz"


def packed_positions(L_dx: int, dim: int = 2, L: float = 1.0, seed: int = 1,
                     tol: float = TOL, max_iter: int = MAX_ITER) -> tuple[np.ndarray, dict]:
    """Packed positions (cached on disk) and the packing report."""
    path = cache_path(L_dx, dim, seed, tol, max_iter)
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
