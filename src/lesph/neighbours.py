"""Cell-linked list and a fixed-capacity Verlet neighbour table with skin.

How it works
------------
* The box is cut into ``nc_a = floor(L_a / r_c)`` cells per axis (``r_c = R + skin``; the grid
  of the domain decomposition), each cut into SUB cells per axis for the search, so every
  neighbour of a particle lies within SUB search cells of its own ((2 SUB + 1)^DIM cells).
* The backend sorts the particles by cell (``Backend.sort_cells``: ``order`` lists particle
  indices cell after cell, within a cell by permanent particle id, ``cell_start`` the first
  slot of each cell).  A row therefore lists its neighbours in an order fixed by the positions
  and ids alone (stencil cell, then id), however the particles are stored or split between
  processes, and every per-particle sum over it rounds the same way.
* The neighbour table is a dense ``(n, cap)`` int32 array (plus a count per particle) of all
  j != i with minimum-image distance < r_c, built by a gather over particles (each row written
  by one thread: no atomics, same order for any thread count).  Rows that overflow ``cap`` are
  counted and the table is regrown and rebuilt (JAX-MD-style fixed capacity with overflow check).
* With a skin the table stays valid while no particle has moved more than skin/2 since the build
  (two particles approach by at most ``skin``), so it is reused across RK stages and steps;
  :meth:`NeighbourList.valid` checks that exactly.  With ``skin = 0`` the table is rebuilt at
  every right-hand-side evaluation.
* At every rebuild at a step boundary the particles are physically reordered by cell
  (``Simulation`` applies the permutation to every per-particle array), so the neighbours of i
  are close to i in memory.

Cells are numbered x-fastest: ``c = cx + nx (cy + ny cz)`` (:func:`cell_index`).
"""

from __future__ import annotations

import math
from collections import namedtuple
from functools import lru_cache

import numpy as np

from .domain import Box, minimum_image
from .gather import body, inline
from .vec import vector_ops

# search cells per cell of radius + skin, per axis: a stencil of (2 SUB + 1)^DIM cells of
# (R + skin)/SUB covers the cutoff sphere with fewer candidates (2D: 25/4 against 9 (R + skin)^2,
# 3D: 125/8 against 27 (R + skin)^3) at more, smaller cells
SUB = 2

# initial row capacity: the expected count in the cutoff disc or sphere times CAP_MARGIN plus
# CAP_EXTRA; an overflowing build regrows to REGROW times the largest row plus CAP_EXTRA / 2
CAP_MARGIN = 1.15
CAP_EXTRA = 8
REGROW = 1.2


@inline
def cell_coordinate(x_a, lo_a, inv_cs_a, nc_a):
    """Integer cell coordinate of position x_a on one axis.  Rounding can put a point just
    below the upper face into cell nc; points outside the box on a non-periodic axis are
    clamped (they are reported as lost by the health check)."""
    c = int(math.floor((x_a - lo_a) * inv_cs_a))
    if c >= nc_a:
        c = nc_a - 1
    if c < 0:
        c = 0
    return c


@inline
def stencil_cell(k, n, periodic):
    """Cell coordinate k on an axis of n cells, taken periodically on a periodic axis; -1 if it
    is outside a non-periodic axis."""
    if 0 <= k < n:
        return k
    if not periodic:
        return -1
    return k % n


@inline
def cell_index(cx, cy, cz, nx, ny):
    """Linear cell index, x fastest (cz = 0 in 2D)."""
    return cx + nx * (cy + ny * cz)


BuildIn = namedtuple("BuildIn", "x order cell_start coords nc length per rc2", module=__name__)
BuildOut = namedtuple("BuildOut", "nbr count")
DisplacementIn = namedtuple("DisplacementIn", "x x0 length per", module=__name__)
DisplacementOut = namedtuple("DisplacementOut", "d2")


@lru_cache(maxsize=None)
def build_body(DIM):
    """Row i of the table: every j != i in the (2 SUB + 1)^DIM search cells around i's with
    |x_ji| < r_c, in cell-scan order; count[i] their number (may exceed the row's capacity:
    the caller regrows).  Branch-free acceptance: each candidate is written at slot m and m
    advances only if it is inside, so the loop has no data-dependent branch to mispredict."""
    v = vector_ops(DIM)
    load, tup, disp, dot = v.load, v.tup, v.disp, v.dot

    @body(f"DIM={DIM}", stage="neighbours.build", fastmath=True)
    def build(i, P, O):
        x, order, cell_start, coords, nbr = P.x, P.order, P.cell_start, P.coords, O.nbr
        length, per, nc = tup(P.length), tup(P.per), tup(P.nc)
        rc2 = P.rc2
        cap = nbr.shape[1]
        xi = load(x, i)
        m = 0
        cx = coords[0, i]
        cy = coords[1, i]
        cz = coords[2, i] if DIM == 3 else 0
        zr = SUB if DIM == 3 else 0
        for oz in range(-zr, zr + 1):
            kz = stencil_cell(cz + oz, nc[DIM - 1], per[DIM - 1]) if DIM == 3 else 0
            if kz < 0:
                continue
            for oy in range(-SUB, SUB + 1):
                ky = stencil_cell(cy + oy, nc[1], per[1])
                if ky < 0:
                    continue
                for ox in range(-SUB, SUB + 1):
                    kx = stencil_cell(cx + ox, nc[0], per[0])
                    if kx < 0:
                        continue
                    c = cell_index(kx, ky, kz, nc[0], nc[1])
                    for s in range(cell_start[c], cell_start[c + 1]):
                        j = order[s]
                        x_ji = disp(xi, load(x, j), length, per)
                        if m < cap:        # always true unless the row overflows
                            nbr[i, m] = j
                        m += (dot(x_ji, x_ji) < rc2) & (j != i)
        O.count[i] = m

    return build


@lru_cache(maxsize=None)
def displacement_body(DIM):
    """d2[i] = |x_i - x0_i|^2 with the minimum image: how far particle i moved since x0."""

    @body(f"DIM={DIM}", stage="neighbours.displacement")
    def displacement(i, P, O):
        d2 = 0.0
        for a in range(DIM):
            d = minimum_image(P.x[a, i] - P.x0[a, i], P.length[a], P.per[a])
            d2 += d * d
        O.d2[i] = d2

    return displacement


class NeighbourList:
    """Neighbour table for all pairs closer than ``radius + skin`` in a :class:`Box`, on the
    arrays of ``backend``.

    Attributes after :meth:`build`: ``nbr`` (n, cap) int32, ``count`` (n,) int32, and the
    positions ``x_build`` the table was built from.
    """

    def __init__(self, box: Box, radius: float, skin: float, backend, cap: int | None = None,
                 halo=None):
        if radius <= 0:
            raise ValueError("neighbour radius must be positive")
        if skin < 0:
            raise ValueError("neighbour skin must be >= 0")
        from .halo import Halo
        self.backend = backend
        # the owned particles' rows only, and the skin check over every process's
        self.halo = halo or Halo(backend)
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
        # cells of radius + skin or more: the grid of the domain decomposition
        self.nc = np.maximum(nc, 1)
        self.inv_cs = self.nc / self.length
        # the search grid: each of those cells cut into SUB^DIM, with a stencil SUB cells wide
        self.nc_search = self.nc * SUB
        self.inv_cs_search = self.nc_search / self.length
        self.cap = int(cap) if cap else 0
        self.nbr = backend.zeros((0, 0), dtype=np.int32)
        self.count = backend.zeros(0, dtype=np.int32)
        self._d2 = None
        self.x_build = None
        self.builds = 0

    def sort(self, x, key=None):
        """Cell permutation of the particles, within a cell by ``key`` (the particle ids; None:
        the index): (order, cell_start, coords)."""
        return self.backend.sort_cells(x, self.lo, self.inv_cs_search, self.nc_search, key)

    def build(self, x, key=None, sorted_data=None, rows: int | None = None) -> None:
        """Build the table from positions ``x`` (DIM, n), wrapped into the box, with neighbours
        in (cell, key) order.  ``rows``: build the rows of the first ``rows`` particles only
        (those a process owns; the others are its halo); default all."""
        be = self.backend
        order, cell_start, coords = (sorted_data if sorted_data is not None
                                     else self.sort(x, key))
        n = self.halo.owned(x.shape[1]) if rows is None else rows
        if self.cap == 0:
            dens = n / float(np.prod(self.length))
            vol = np.pi * self.rc ** 2 if x.shape[0] == 2 else 4.0 / 3.0 * np.pi * self.rc ** 3
            self.cap = max(16, int(CAP_MARGIN * dens * vol) + CAP_EXTRA)
        while True:
            if self.nbr.shape != (n, self.cap):
                self.nbr = be.empty((n, self.cap), dtype=np.int32)
                self.count = be.empty(n, dtype=np.int32)
            be.launch(build_body(x.shape[0]), n,
                      BuildIn(x, order, cell_start, coords, be.constant(self.nc_search),
                              be.constant(self.length), be.constant(self.per),
                              self.rc * self.rc), BuildOut(self.nbr, self.count))
            mx = int(be.max(self.count)) if n else 0
            if mx <= self.cap:
                break
            self.cap = int(mx * REGROW) + CAP_EXTRA // 2
        self.x_build = be.copy(x)
        self.builds += 1

    def reorder_and_build(self, x, key=None):
        """Sort the particles by (cell, key) and build the table on the sorted positions.

        Returns ``order`` (new particle k is old particle order[k]); the caller must apply it
        to every per-particle array, ``x`` included, which is built from as ``x[:, order]``.
        """
        be = self.backend
        order, cell_start, coords = self.sort(x, key)
        n = x.shape[1]
        self.build(be.permute(x, order),
                   sorted_data=(be.arange(n), cell_start, be.permute(coords, order)))
        return order

    def valid(self, x, ahead: float = 0.0) -> bool:
        """True while every particle is within skin/2 - ``ahead`` of where the table was built
        (``ahead``: a distance the particles are still to move on this table, m)."""
        if self.x_build is None or self.x_build.shape != x.shape:
            return False
        reach = 0.5 * self.skin - ahead
        if reach <= 0.0:
            return False
        return self.max_displacement2(x, self.x_build) < reach * reach

    def max_displacement2(self, x, x0) -> float:
        """max_i |x_i - x0_i|^2 (minimum image) over the owned particles of every process."""
        be = self.backend
        n = x.shape[1]
        if self._d2 is None or self._d2.shape[0] != n:
            self._d2 = be.empty(n)
        be.launch(displacement_body(x.shape[0]), self.halo.owned(n),
                  DisplacementIn(x, x0, be.constant(self.length), be.constant(self.per)),
                  DisplacementOut(self._d2))
        return self.halo.max(self._d2)

    def pairs(self) -> set[tuple[int, int]]:
        """All (i, j) in the table (for tests)."""
        nbr, count = self.backend.to_host(self.nbr), self.backend.to_host(self.count)
        out = set()
        for i in range(count.size):
            for j in nbr[i, : count[i]]:
                out.add((i, int(j)))
        return out
