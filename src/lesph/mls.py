"""Moving-least-squares interpolation of particle fields onto a regular grid   [docs/physics.md §9.2].

At every grid node x_g the linear-basis MLS fit minimises

    sum_j W_G(|x_j - x_g|) V_j [f_j - a - b.(x_j - x_g)]^2,   W_G(r) = exp(-r^2/sigma^2), r <= R,

and returns f(x_g) = a.  With d_j = x_j - x_g and the moments m00 = sum w_j, m = sum w_j d_j,
M' = sum w_j d_j (x) d_j, r0 = sum w_j f_j, r' = sum w_j f_j d_j (w_j = W_G V_j), the normal
equations [[m00, m^T], [m, M']] (a, b) = (r0, r') give, by the Schur complement,

    a = (r0 - m . M'^-1 r') / (m00 - m . M'^-1 m),

and the fit reproduces linear fields exactly.  sigma = R/3 (the Gaussian truncated at 3 sigma),
R = 4 dx the SPH kernel radius.  Nodes are x_g = lo + (i + 0) L/N_g, i = 0..N_g-1 per axis: the
periodic endpoint is not duplicated.  Displacements use the minimum image on periodic axes, so
the grid sees the particles across the faces.

Implementation: particles are sorted into cells of side >= R by the backend; each grid node is
one item of a body that gathers from the 3^DIM cells around it (no atomics).  A node whose
moment matrix is singular (fewer than DIM + 1 non-collinear particles in reach) gets NaN, so
holes show instead of being filled silently; :func:`fill_holes` fills them, explicitly and
counted, where a transform needs a complete grid.
"""

from __future__ import annotations

import math
from collections import namedtuple
from functools import lru_cache

import numpy as np
from numba import int64

from .domain import Box
from .gather import body, inline
from .neighbours import stencil_cell
from .vec import vector_ops

SIGMA_OVER_R = 1.0 / 3.0
# a node's moment matrix M is singular when |det M| < SINGULAR * prod(diag M) (scale-free)
SINGULAR = 1e-10

MLSIn = namedtuple("MLSIn", "x V f lo length per R2 inv_s2 Ng order cell_start nc",
                   module=__name__)
MLSOut = namedtuple("MLSOut", "f_grid")


def grid_nodes(box: Box, Ng: int) -> list[np.ndarray]:
    """The 1D node coordinates per axis, lo + i L/Ng, i = 0..Ng-1 (no periodic endpoint)."""
    return [lo + np.arange(Ng) * (hi - lo) / Ng for lo, hi in zip(box.lo, box.hi)]


@lru_cache(maxsize=None)
def mls_body(DIM):
    """f_grid[g] = the MLS value of f at grid node g (x-fastest numbering, like the cells)."""
    v = vector_ops(DIM)
    zero, mzero, dot, axpy, outer_axpy, matvec, det, inverse, tup, load, disp = (
        v.zero, v.mzero, v.dot, v.axpy, v.outer_axpy, v.matvec, v.det, v.inverse, v.tup, v.load,
        v.disp)

    if DIM == 2:
        @inline
        def node_position(g, Ng, lo, length):
            """x_g = lo + i L/Ng of node g = i_x + Ng i_y."""
            return (lo[0] + (g % Ng) * length[0] / Ng, lo[1] + (g // Ng) * length[1] / Ng)
    else:
        @inline
        def node_position(g, Ng, lo, length):
            """x_g = lo + i L/Ng of node g = i_x + Ng (i_y + Ng i_z)."""
            return (lo[0] + (g % Ng) * length[0] / Ng, lo[1] + ((g // Ng) % Ng) * length[1] / Ng,
                    lo[2] + (g // (Ng * Ng)) * length[2] / Ng)

    @body(f"DIM={DIM}", stage="mls.node", fastmath=True)
    def node(g, P, O):
        gi = int64(g)       # a launcher may hand an unsigned index: node arithmetic in int64
        Ng = P.Ng
        nc, length, per, lo = tup(P.nc), tup(P.length), tup(P.per), tup(P.lo)
        m00 = 0.0
        m = zero()
        Mp = mzero()
        r0 = 0.0
        rp = zero()
        xg = node_position(gi, Ng, lo, length)
        # the 3^DIM cells around the node's (fewer on an axis with < 3 cells: the whole axis)
        nstencil = 1
        for a in range(DIM):
            nstencil *= min(3, nc[a])
        for s in range(nstencil):
            cell = 0
            stride = 1
            rem_s = s
            rem_g = gi
            skip = False
            for a in range(DIM):
                ia = rem_g % Ng
                rem_g //= Ng
                if nc[a] < 3:
                    ca = rem_s % nc[a]
                    rem_s //= nc[a]
                else:
                    ka = min(ia * nc[a] // Ng, nc[a] - 1) + rem_s % 3 - 1    # node's cell +-1
                    ca = stencil_cell(ka, nc[a], per[a])
                    rem_s //= 3
                    skip |= ca < 0
                cell += ca * stride
                stride *= nc[a]
            if skip:
                continue
            for k in range(P.cell_start[cell], P.cell_start[cell + 1]):
                j = P.order[k]
                d = disp(xg, load(P.x, j), length, per)
                r2 = dot(d, d)
                if r2 > P.R2:
                    continue
                w = math.exp(-r2 * P.inv_s2) * P.V[j]
                fj = P.f[j]
                m00 += w
                m = axpy(w, d, m)
                Mp = outer_axpy(w, d, d, Mp)
                r0 += w * fj
                rp = axpy(w * fj, d, rp)
        scale = m00
        for a in range(DIM):
            scale *= Mp[a * DIM + a]
        dMp = det(Mp)
        if scale <= 0.0 or dMp == 0.0:
            O.f_grid[g] = math.nan
            return
        Mi = inverse(Mp, 0.0)
        schur = m00 - dot(m, matvec(Mi, m))
        if abs(dMp * schur) < SINGULAR * scale:
            O.f_grid[g] = math.nan
            return
        O.f_grid[g] = (r0 - dot(m, matvec(Mi, rp))) / schur

    return node


def mls_to_grid(x: np.ndarray, V: np.ndarray, fields: np.ndarray, box: Box, Ng: int, R: float,
                sigma: float | None = None, backend=None) -> np.ndarray:
    """Interpolate ``fields`` (nf, n) or (n,) given at particles x (DIM, n) with volumes V onto the
    Ng^DIM grid of :func:`grid_nodes`.  Returns (nf, Ng, ..., Ng) (or (Ng, ..., Ng) for one field)
    indexed [c, i_x, i_y(, i_z)], a host array.  sigma defaults to R/3; ``backend`` defaults to
    the CPU backend (leaving the process's thread count as it is)."""
    if backend is None:
        from .backends import make
        backend = make("cpu", None)
    x = np.ascontiguousarray(x, dtype=np.float64)
    dim, n = x.shape
    one = np.ndim(fields) == 1
    f = np.ascontiguousarray(np.atleast_2d(fields), dtype=np.float64)
    if f.shape[1] != n or V.shape != (n,):
        raise ValueError(f"fields {f.shape} and volumes {V.shape} must match {n} particles")
    if Ng < 1:
        raise ValueError(f"grid size Ng must be >= 1, got {Ng}")
    if R <= 0:
        raise ValueError(f"radius R must be > 0, got {R}")
    lo, L, per = box.arrays()
    nc = np.maximum(1, np.floor(L / R).astype(np.int64))
    be = backend
    xd = be.to_device(x)
    order, cell_start, _ = be.sort_cells(xd, lo, nc / L, nc)
    s = float(sigma if sigma is not None else SIGMA_OVER_R * R)
    Vd = be.to_device(np.ascontiguousarray(V, dtype=np.float64))
    out = np.empty((f.shape[0], Ng ** dim))
    grid = be.empty(Ng ** dim)
    for c in range(f.shape[0]):
        be.launch(mls_body(dim), Ng ** dim,
                  MLSIn(xd, Vd, be.to_device(f[c]), be.constant(lo), be.constant(L),
                        be.constant(per), float(R * R), 1.0 / (s * s), int(Ng), order,
                        cell_start, be.constant(nc)), MLSOut(grid))
        out[c] = be.to_host(grid)
    # node g = i_x + Ng (i_y + Ng i_z): reshape in reversed axis order, then transpose to [x, y, z]
    grid = out.reshape((f.shape[0],) + (Ng,) * dim).transpose((0,) + tuple(range(dim, 0, -1)))
    return grid[0] if one else grid


def fill_holes(g: np.ndarray) -> tuple[np.ndarray, int]:
    """(copy of the periodic grid field g, (..., N, N)) with every NaN node replaced by the mean
    of its finite axis neighbours, repeated until none is left; and the number of holes filled
    (per component grid).  For FFT-based diagnostics on a field whose particles left a void
    wider than the MLS radius; images keep the holes."""
    g = np.array(g, dtype=float)
    holes = int(np.isnan(g.reshape(-1, *g.shape[-2:])[0]).sum())
    axes = (-2, -1)
    bad = np.isnan(g)
    while bad.any():
        vals = np.where(bad, 0.0, g)
        ok = (~bad).astype(float)
        s = sum(np.roll(vals, sh, axis=a) for a in axes for sh in (1, -1))
        c = sum(np.roll(ok, sh, axis=a) for a in axes for sh in (1, -1))
        fill = bad & (c > 0)
        if not fill.any():              # a component grid with no finite value at all
            raise ValueError("fill_holes: the grid has no finite value")
        g[fill] = s[fill] / c[fill]
        bad &= ~fill
    return g, holes
