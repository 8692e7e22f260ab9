"""Moving-least-squares interpolation of particle fields onto a regular grid   [spec §9.2].

At every grid node x_g the linear-basis MLS fit minimises

    sum_j W_G(|x_j - x_g|) V_j [f_j - a - b.(x_j - x_g)]^2,   W_G(r) = exp(-r^2/sigma^2), r <= R,

and returns f(x_g) = a.  In matrix form M (a, b) = sum_j W_G V_j f_j P_j with P_j = (1, x_j - x_g)
and M = sum_j W_G V_j P_j P_j^T; the fit reproduces linear fields exactly.  sigma = R/3 (the
Gaussian truncated at 3 sigma), R = 4 dx the SPH kernel radius.  Nodes are x_g = lo + (i + 0) L/N_g,
i = 0..N_g-1 per axis: the periodic endpoint is not duplicated.  Displacements use the minimum
image on periodic axes, so the grid sees the particles across the faces.

Implementation: particles are binned with the neighbour module's counting sort into cells of side
>= R; each grid node gathers from the 3^DIM cells around it (parallel over nodes, no atomics).
A node whose moment matrix is singular (fewer than DIM + 1 non-collinear particles in reach) gets
NaN, so holes show instead of being filled silently; :func:`fill_holes` fills them, explicitly
and counted, where a transform needs a complete grid.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .domain import Box
from .neighbours import counting_sort_cells

SIGMA_OVER_R = 1.0 / 3.0


def grid_nodes(box: Box, Ng: int) -> list[np.ndarray]:
    """The 1D node coordinates per axis, lo + i L/Ng, i = 0..Ng-1 (no periodic endpoint)."""
    return [lo + np.arange(Ng) * (hi - lo) / Ng for lo, hi in zip(box.lo, box.hi)]


@nb.njit(parallel=True, cache=True)
def _mls(x, V, f, lo, L, per, R, sigma, Ng, order, cell_start, nc, out):
    for g in nb.prange(out.shape[1]):
        _mls_node(g, x, V, f, lo, L, per, R, sigma, Ng, order, cell_start, nc, out)


@nb.njit(cache=True)
def _mls_node(g, x, V, f, lo, L, per, R, sigma, Ng, order, cell_start, nc, out):
    dim = x.shape[0]
    nf = f.shape[0]
    R2 = R * R
    inv_s2 = 1.0 / (sigma * sigma)
    if True:
        # node coordinates, x-fastest numbering like the cells
        xg = np.empty(dim)
        cg = np.empty(dim, dtype=np.int64)
        rem = g
        for a in range(dim):
            ia = rem % Ng
            rem //= Ng
            xg[a] = lo[a] + ia * L[a] / Ng
            c = int(np.floor(ia * nc[a] / Ng))
            cg[a] = min(c, nc[a] - 1)
        M = np.zeros((dim + 1, dim + 1))
        rhs = np.zeros((dim + 1, nf))
        P = np.empty(dim + 1)
        P[0] = 1.0
        # loop over the 3^dim surrounding cells (fewer when an axis has < 3 cells)
        nstencil = 1
        for a in range(dim):
            nstencil *= min(3, nc[a])
        for s in range(nstencil):
            cell = 0
            stride = 1
            rem = s
            skip = False
            for a in range(dim):
                if nc[a] < 3:
                    # so few cells that the stencil is the whole axis
                    ca = rem % nc[a]
                    rem //= nc[a]
                else:
                    ca = cg[a] + rem % 3 - 1
                    rem //= 3
                    if ca < 0 or ca >= nc[a]:
                        if per[a]:
                            ca %= nc[a]
                        else:
                            skip = True
                cell += ca * stride
                stride *= nc[a]
            if skip:
                continue
            for k in range(cell_start[cell], cell_start[cell + 1]):
                j = order[k]
                r2 = 0.0
                for a in range(dim):
                    d = x[a, j] - xg[a]
                    if per[a]:
                        d -= L[a] * np.rint(d / L[a])
                    P[a + 1] = d
                    r2 += d * d
                if r2 > R2:
                    continue
                w = np.exp(-r2 * inv_s2) * V[j]
                for p in range(dim + 1):
                    for q in range(dim + 1):
                        M[p, q] += w * P[p] * P[q]
                    for c in range(nf):
                        rhs[p, c] += w * P[p] * f[c, j]
        # scale-free singularity test: det of the moments normalised by their diagonal
        scale = 1.0
        for p in range(dim + 1):
            scale *= M[p, p]
        if scale <= 0.0 or abs(np.linalg.det(M)) < 1e-10 * scale:
            for c in range(nf):
                out[c, g] = np.nan
            return
        sol = np.linalg.solve(M, rhs)
        for c in range(nf):
            out[c, g] = sol[0, c]


def mls_to_grid(x: np.ndarray, V: np.ndarray, fields: np.ndarray, box: Box, Ng: int, R: float,
                sigma: float | None = None) -> np.ndarray:
    """Interpolate ``fields`` (nf, n) or (n,) given at particles x (DIM, n) with volumes V onto the
    Ng^DIM grid of :func:`grid_nodes`.  Returns (nf, Ng, ..., Ng) (or (Ng, ..., Ng) for one field)
    indexed [c, i_x, i_y(, i_z)].  sigma defaults to R/3."""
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
    order, cell_start, _ = counting_sort_cells(x, lo, nc / L, nc)
    out = np.empty((f.shape[0], Ng ** dim))
    _mls(x, np.ascontiguousarray(V, dtype=np.float64), f, lo, L, per, float(R),
         float(sigma if sigma is not None else SIGMA_OVER_R * R), int(Ng),
         order, cell_start, nc, out)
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
