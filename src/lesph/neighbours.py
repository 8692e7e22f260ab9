"""Cell-linked list (counting sort) and a fixed-capacity Verlet neighbour list with skin.

How it works
------------
* The box is cut into ``nc_a = floor(L_a / r_c)`` cells per axis (``r_c = R + skin``), so every
  neighbour of a particle lies in its own or an adjacent cell (3^DIM cells).
* Particles are binned and ordered by cell with a stable counting sort (O(n)); ``order`` lists
  particle indices cell after cell, ``cell_start`` the first slot of each cell.
* The neighbour list is a dense ``(n, cap)`` int32 table (plus a count per particle) of all j != i
  with minimum-image distance < r_c, built by a parallel gather over particles (each row written
  by one thread: no atomics, same order for any thread count).  Rows that overflow ``cap`` are
  counted and the table is regrown and rebuilt (JAX-MD-style fixed capacity with overflow check).
* With a skin the list stays valid while no particle has moved more than skin/2 since the build
  (two particles approach by at most ``skin``), so it is reused across RK stages and steps;
  :meth:`NeighbourList.valid` checks that exactly.  With ``skin = 0`` the list is rebuilt at every
  right-hand-side evaluation.
* At every rebuild at a step boundary the particles are physically reordered by cell
  (``Simulation`` applies the permutation to every per-particle array), so the neighbours of i
  are close to i in memory.

Cells are numbered x-fastest: ``c = cx + nx (cy + ny cz)``.
"""

from __future__ import annotations

from collections import namedtuple
from functools import lru_cache

import numba as nb
import numpy as np

from .backends import cpu
from .domain import Box
from .vec import vector_ops


class NeighbourOverflow(RuntimeError):
    pass


@nb.njit(cache=True)
def _cell_coords(x, lo, inv_cs, nc, coords):
    dim, n = x.shape
    for i in range(n):
        for a in range(dim):
            c = int(np.floor((x[a, i] - lo[a]) * inv_cs[a]))
            # rounding can put a point just below the upper face into cell nc; points on a
            # non-periodic axis outside the box are clamped (they are reported as lost elsewhere)
            if c >= nc[a]:
                c = nc[a] - 1
            if c < 0:
                c = 0
            coords[a, i] = c


@nb.njit(cache=True)
def counting_sort_cells(x, lo, inv_cs, nc):
    """Stable counting sort of particles by cell. Returns (order, cell_start, coords)."""
    dim, n = x.shape
    coords = np.empty((dim, n), dtype=np.int64)
    _cell_coords(x, lo, inv_cs, nc, coords)
    ncell = 1
    for a in range(dim):
        ncell *= nc[a]
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = 0
        for a in range(dim - 1, -1, -1):
            c = c * nc[a] + coords[a, i]
        cell[i] = c
    cell_start = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        cell_start[cell[i] + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return order, cell_start, coords


BuildIn = namedtuple("BuildIn", "x order cell_start coords nc L per rc2", module=__name__)
BuildOut = namedtuple("BuildOut", "nbr count")


@lru_cache(maxsize=None)
def build_body(DIM):
    """Row i of the table: every j != i in the 3^DIM cells around i's with |x_ji| < r_c, in
    cell-scan order; count[i] their number (may exceed the row's capacity: the caller
    regrows).  Branch-free acceptance: each candidate is written at slot m and m advances only
    if it is inside, so the loop has no data-dependent branch to mispredict."""
    v = vector_ops(DIM)
    load, tup, disp, dot = v.load, v.tup, v.disp, v.dot

    @cpu.body(f"DIM={DIM}")
    def body(i, P, O):
        x, order, cell_start, coords, nbr = P.x, P.order, P.cell_start, P.coords, O.nbr
        L, per, nc = tup(P.L), tup(P.per), tup(P.nc)
        rc2 = P.rc2
        cap = nbr.shape[1]
        xi = load(x, i)
        m = 0
        cx = coords[0, i]
        cy = coords[1, i]
        cz = coords[2, i] if DIM == 3 else 0
        zr = 1 if DIM == 3 else 0
        for oz in range(-zr, zr + 1):
            kz = cz + oz
            if DIM == 3:
                if kz < 0 or kz >= nc[DIM - 1]:
                    if per[DIM - 1] == 0:
                        continue
                    kz = kz % nc[DIM - 1]
            for oy in range(-1, 2):
                ky = cy + oy
                if ky < 0 or ky >= nc[1]:
                    if per[1] == 0:
                        continue
                    ky = ky % nc[1]
                for ox in range(-1, 2):
                    kx = cx + ox
                    if kx < 0 or kx >= nc[0]:
                        if per[0] == 0:
                            continue
                        kx = kx % nc[0]
                    c = kx + nc[0] * (ky + nc[1] * kz)
                    for s in range(cell_start[c], cell_start[c + 1]):
                        j = order[s]
                        x_ji = disp(xi, load(x, j), L, per)
                        if m < cap:        # always true unless the row overflows
                            nbr[i, m] = j
                        m += (dot(x_ji, x_ji) < rc2) & (j != i)
        O.count[i] = m

    return body


@nb.njit(cache=True)
def _max_displacement2(x, x0, length, per):
    dim, n = x.shape
    best = 0.0
    for i in range(n):
        r2 = 0.0
        for a in range(dim):
            d = x[a, i] - x0[a, i]
            if per[a]:
                if d > 0.5 * length[a]:
                    d -= length[a]
                elif d < -0.5 * length[a]:
                    d += length[a]
            r2 += d * d
        if r2 > best:
            best = r2
    return best


class NeighbourList:
    """Neighbour table for all pairs closer than ``radius + skin`` in a :class:`Box`.

    Attributes after :meth:`build`: ``nbr`` (n, cap) int32, ``count`` (n,) int32, and the
    positions ``x_build`` the table was built from.
    """

    def __init__(self, box: Box, radius: float, skin: float = 0.0, cap: int | None = None):
        if radius <= 0:
            raise ValueError("neighbour radius must be positive")
        if skin < 0:
            raise ValueError("neighbour skin must be >= 0")
        self.box = box
        self.radius = float(radius)
        self.skin = float(skin)
        self.rc = self.radius + self.skin
        self.lo, self.length, self.per = box.arrays()
        nc = np.floor(self.length / self.rc).astype(np.int64)
        for a in range(box.dim):
            if box.periodic[a] and nc[a] < 3:
                raise ValueError(
                    f"periodic box axis {a} of length {self.length[a]:g} is shorter than 3 cutoffs "
                    f"(radius + skin = {self.rc:g}); use a larger box or a smaller kernel")
        self.nc = np.maximum(nc, 1)
        self.inv_cs = self.nc / self.length
        self.cap = int(cap) if cap else 0
        self.nbr = np.zeros((0, 0), dtype=np.int32)
        self.count = np.zeros(0, dtype=np.int32)
        self.x_build = None
        self.builds = 0

    def sort(self, x: np.ndarray):
        """Cell permutation of the particles: (order, cell_start, coords)."""
        return counting_sort_cells(x, self.lo, self.inv_cs, self.nc)

    def build(self, x: np.ndarray, sorted_data=None) -> None:
        """Build the table from positions ``x`` (DIM, n), wrapped into the box."""
        order, cell_start, coords = sorted_data if sorted_data is not None else self.sort(x)
        n = x.shape[1]
        if self.cap == 0:
            # expected count in the cutoff sphere from the mean density, plus margin
            dens = n / float(np.prod(self.length))
            vol = np.pi * self.rc ** 2 if x.shape[0] == 2 else 4.0 / 3.0 * np.pi * self.rc ** 3
            self.cap = max(16, int(1.3 * dens * vol) + 8)
        while True:
            if self.nbr.shape != (n, self.cap):
                self.nbr = np.empty((n, self.cap), dtype=np.int32)
                self.count = np.empty(n, dtype=np.int32)
            cpu.launch(build_body(x.shape[0]), n,
                       BuildIn(x, order, cell_start, coords, self.nc, self.length, self.per,
                               self.rc * self.rc), BuildOut(self.nbr, self.count))
            mx = int(self.count.max()) if n else 0
            if mx <= self.cap:
                break
            self.cap = int(mx * 1.2) + 4
        self.x_build = x.copy()
        self.builds += 1

    def reorder_and_build(self, x: np.ndarray) -> np.ndarray:
        """Sort the particles by cell and build the table on the sorted positions.

        Returns ``order`` (new particle k is old particle order[k]); the caller must apply it
        to every per-particle array, ``x`` included, which is built from as ``x[:, order]``.
        """
        order, cell_start, coords = self.sort(x)
        self.build(np.ascontiguousarray(x[:, order]),
                   (np.arange(x.shape[1]), cell_start, np.ascontiguousarray(coords[:, order])))
        return order

    def valid(self, x: np.ndarray) -> bool:
        """True while every particle is within skin/2 of where the table was built."""
        if self.x_build is None or self.x_build.shape != x.shape:
            return False
        if self.skin == 0.0:
            return False
        d2 = _max_displacement2(x, self.x_build, self.length, self.per)
        return d2 < (0.5 * self.skin) ** 2

    def pairs(self) -> set[tuple[int, int]]:
        """All (i, j) in the table (for tests)."""
        out = set()
        for i in range(self.count.size):
            for j in self.nbr[i, : self.count[i]]:
                out.add((i, int(j)))
        return out
