"""Shepard interpolation of particle values at arbitrary points (the cavity's centrelines, a
run's initial state from another run's checkpoint: :mod:`lesph.init_from`)."""

from __future__ import annotations

import numba as nb
import numpy as np

from .kernels import kernel_norm, kernel_radius, wendland_c2_W


@nb.njit(cache=True)
def _shepard(x, f, V, points, h, norm, R, lo, ncell, order, start, out, wsum):
    dim, k = points.shape
    nf = f.shape[0]
    R2 = R * R
    c = np.zeros(3, np.int64)
    for p in range(k):
        for d in range(dim):
            c[d] = int((points[d, p] - lo[d]) / R)
        acc = np.zeros(nf)
        w_tot = 0.0
        # the 3^dim cells around the point's cell; the candidates of a cell in particle order
        for cz in range(c[2] - 1 if dim == 3 else 0, c[2] + 2 if dim == 3 else 1):
            for cy in range(c[1] - 1, c[1] + 2):
                for cx in range(c[0] - 1, c[0] + 2):
                    if cx < 0 or cy < 0 or cz < 0 or cx >= ncell[0] or cy >= ncell[1] \
                            or cz >= ncell[2]:
                        continue
                    cell = (cz * ncell[1] + cy) * ncell[0] + cx
                    for s in range(start[cell], start[cell + 1]):
                        j = order[s]
                        r2 = 0.0
                        for d in range(dim):
                            dd = points[d, p] - x[d, j]
                            r2 += dd * dd
                        if r2 >= R2:
                            continue
                        w = wendland_c2_W(np.sqrt(r2), h, norm) * V[j]
                        w_tot += w
                        for q in range(nf):
                            acc[q] += f[q, j] * w
        wsum[p] = w_tot
        for q in range(nf):
            out[q, p] = acc[q] / w_tot if w_tot > 0.0 else np.nan


def shepard(x, f, V, points, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Shepard interpolation  f(p) = sum_j f_j W(|p - x_j|, h) V_j / sum_j W(|p - x_j|, h) V_j
    [docs/physics.md §1 for W] of the particle values f (nf, n) at ``points`` (DIM, k), over the
    particles at x (DIM, n) of volumes V (n,).  Returns (values (nf, k), the weight sums
    sum_j W V_j (k,)); a point with no particle within the kernel radius R = 2h has weight 0
    and NaN values.  Each point's sum runs over its 3^DIM cells of side R in cell order, then
    particle order, so the result does not depend on anything but the arguments."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    f = np.ascontiguousarray(np.atleast_2d(f), dtype=np.float64)
    V = np.ascontiguousarray(V, dtype=np.float64)
    points = np.ascontiguousarray(points, dtype=np.float64)
    dim = x.shape[0]
    if points.shape[0] != dim or f.shape[1] != x.shape[1] or V.shape != (x.shape[1],):
        raise ValueError(f"shepard: x {x.shape}, f {f.shape}, V {V.shape} and points "
                         f"{points.shape} do not fit together")
    R = kernel_radius(h)
    out = np.full((f.shape[0], points.shape[1]), np.nan)
    wsum = np.zeros(points.shape[1])
    if x.shape[1] == 0 or points.shape[1] == 0:
        return out, wsum
    lo = np.zeros(3)
    lo[:dim] = np.minimum(x.min(axis=1), points.min(axis=1)) - R
    hi = np.maximum(x.max(axis=1), points.max(axis=1)) + R
    ncell = np.ones(3, np.int64)
    ncell[:dim] = np.floor((hi - lo[:dim]) / R).astype(np.int64) + 1
    ci = np.floor((x - lo[:dim, None]) / R).astype(np.int64)
    cell = ci[0] + ncell[0] * (ci[1] + (ncell[1] * ci[2] if dim == 3 else 0))
    order = np.argsort(cell, kind="stable")
    start = np.searchsorted(cell[order], np.arange(int(np.prod(ncell)) + 1))
    _shepard(x, f, V, points, float(h), kernel_norm(dim, h), R, lo, ncell, order, start, out,
             wsum)
    return out, wsum
