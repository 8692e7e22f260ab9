"""Per-particle bodies: the unit of work that every backend runs, written once.

A *body* is a Python function ``body(i, P, O)`` that reads the namedtuple of inputs ``P``
(arrays and scalars) and writes particle (or grid node) i's outputs in the namedtuple ``O``,
each slot once.  Bodies never allocate, raise or call NumPy ufuncs (``math`` functions only), so
the same source compiles for the CPU (``numba.njit`` inside a ``prange`` loop) and for a
``numba.cuda`` kernel (one thread per i); the backends (:mod:`lesph.backends`) do the
compiling and launching, nothing else in lesph does.

Most bodies are *pair gathers*: for particle i, a loop over its neighbour-table row that hands
each neighbour j inside the kernel radius to a pair function.  That loop exists once, in
:func:`pair_gather`; a pass of a scheme is three small inline functions:

    init(i, P)                             -> (c, acc): per-particle constants c, accumulators acc
    pair(c, acc, j, x_ji, r2, r, F, P)     -> acc, the accumulators with pair (i, j) added
    finish(i, c, acc, P, O)                writes particle i's outputs

with ``x_ji = x_j - x_i`` the minimum-image displacement, r2 = |x_ji|^2, r = |x_ji| and
F = F(r) of the kernel (grad_i W_ij = -F x_ji, :mod:`lesph.kernels`).  The accumulators are
tuples of scalars and small vectors (registers after inlining); the order of the sum over j is
the row order of the neighbour table, which is fixed by (cell, particle) order: results do not
depend on the thread count.

Geometry inputs of every pair gather come first in its input tuple (:data:`GEOMETRY_FIELDS`).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from .kernels import wendland_c2_F

# Inputs every neighbour gather needs: positions, neighbour table (rows and counts), box edge
# lengths and periodic flags, smoothing length, kernel normalisation, squared kernel radius.
# Input tuples are flat (geometry fields first, then the pass's own): Numba's parfor lowering
# rejects nested tuples of arrays.
GEOMETRY_FIELDS = ("x", "nbr", "nnbr", "length", "per", "h", "kernel_norm", "R2")


def inline(f):
    """Decorator for the small functions bodies are composed of: inlined at Numba IR level
    into every body (and so into every CPU launcher or CUDA kernel) that calls them."""
    return nb.njit(inline="always")(f)


class Body:
    """A per-particle body: the Python function and the names backends key it by.

    ``key`` identifies the specialisation (module, factory and compile-time options) for the
    compiled-kernel caches; ``stage`` names it in timings (e.g. ``"les.closures"``).
    ``fastmath``: whether the backend may reassociate and contract (fused multiply-add) the
    body's arithmetic.  True only for bodies whose innermost loop is a loop over neighbours or
    cells (the pair gathers, the neighbour build, the MLS nodes): there the CPU vectorises that
    loop, whose shape is fixed by particle i's own neighbours.  False for every pointwise body
    (the EOS, the wall passes, the diagnostics' per-particle terms) and the updates of the
    integrated state (the Runge-Kutta stages, the periodic wrap, the skin check): in a pointwise
    body the innermost loop is the launcher's loop over i itself, which LLVM vectorises, and
    under fast-math its vector body and its scalar remainder may round the same formula
    differently, so that particle i's value would depend on where i falls in a thread's chunk
    or a rank's block (measured: m e(rho) of the energy sums, in the last n mod 4 particles).
    Compiled as written, both round alike.

    ``rows``: for a pair gather, its row-buffer form (:class:`Rows`), which the CPU runs
    instead of ``py_func``; None for every other body.
    """

    __slots__ = ("py_func", "key", "stage", "fastmath", "rows")

    def __init__(self, py_func, key: str, stage: str, fastmath: bool = True):
        self.py_func = py_func
        self.rows = None
        self.key = key
        self.stage = stage
        self.fastmath = fastmath

    def __repr__(self):
        return f"Body({self.key})"


# every body made in this process (factories are lru-cached, so one object per specialisation):
# the PTX compile test walks this registry
REGISTRY: dict[str, Body] = {}


def body(spec: str = "", stage: str | None = None, fastmath: bool = False):
    """Decorator: make ``f(i, P, O)`` a :class:`Body`.  ``spec`` names the factory's
    compile-time options (e.g. ``"DIM=2"``); ``stage`` the timing label (default: module and
    function name); ``fastmath`` as for :class:`Body`."""

    def deco(f):
        key = f"{f.__module__}.{f.__qualname__}|{spec}|fastmath={fastmath}"
        b = Body(f, key, stage or f"{f.__module__.rsplit('.', 1)[-1]}.{f.__name__}", fastmath)
        REGISTRY[key] = b
        return b

    return deco


def inputs(name: str, fields: str, module: str, geometry: bool = True):
    """namedtuple type for a body's inputs: the geometry fields (for a pair gather) followed by
    ``fields``.  ``module`` must be the defining module's ``__name__`` and ``name`` its attribute
    there: the type is pickled by reference into Numba's cache index."""
    head = GEOMETRY_FIELDS if geometry else ()
    return namedtuple(name, head + tuple(fields.split()), module=module)


# kinds of per-particle outputs: shape (n,), (DIM, n), (DIM*DIM, n), and the per-particle power
# of every budget term, (n, len(BUDGET_TERMS)) with the budget on and (0, ...) with it off
SCALAR, VECTOR, MATRIX, POWER = "scalar", "vector", "matrix", "power"
KINDS = (SCALAR, VECTOR, MATRIX, POWER)


def outputs(name: str, module: str, **kinds: str) -> type:
    """namedtuple type of a body's outputs, ``field=kind`` in order; ``module`` and ``name`` as
    for :func:`inputs` (the type is pickled by reference).  The kinds are kept on
    the type as ``KINDS``."""
    for f, k in kinds.items():
        if k not in KINDS:
            raise ValueError(f"{name}.{f}: unknown output kind {k!r}")
    t = namedtuple(name, tuple(kinds), module=module)
    t.KINDS = dict(kinds)
    return t


@inline
def _always(i, P):
    return True


class Rows:
    """The row-buffer form of a pair gather: ``func(i, P, O, S)``, where ``S = alloc(cap)`` are
    the row buffers (for rows of up to ``cap`` entries) that the caller allocates once for a
    chunk of particles and hands to each of them in turn."""

    __slots__ = ("func", "alloc")

    def __init__(self, func, alloc):
        self.func = func
        self.alloc = alloc


def pair_gather(vec, init, pair, finish, stage: str, spec: str, coincident: bool = True,
                active=None):
    """The neighbour loop of lesph: a :class:`Body` that, for particle i, runs ``init``, then
    ``pair`` for every table entry j with 0 < |x_ji| < R (``coincident=True`` also admits
    |x_ji| = 0, where grad W = 0 but W does not vanish), then ``finish``.  ``active(i, P)``,
    if given, is an inline predicate: where it is False the loop is skipped and ``finish``
    gets the accumulators of ``init`` (the wall pass, whose fluid particles gather nothing).

    Two skeletons run the same init, pair and finish over the same j in the same (table) order:

    * ``py_func``, one loop over the row that tests each entry and calls ``pair`` for those
      inside R (the GPU's: one thread per particle);
    * ``rows.func`` (the CPU's), two loops: the first computes x_ji and r^2 of every entry and
      keeps those inside R in contiguous row buffers (x_ji, r^2, j; branch-free: every entry
      is written at slot m and m moves on only if it is kept), the second calls ``pair`` for
      each kept slot.  The second loop has no early exit and reads x_ji and r^2 at unit
      stride, so the compiler vectorises it across neighbours (gathering the neighbour fields
      by j); in the single loop the rejected entries (21 % of a row with the default skin)
      and the test would take vector lanes or stop vectorisation.

    ``vec`` is :func:`lesph.vec.vector_ops` of the dimension.  The box arrays become tuples once
    per particle (``vec.tup``), so the pair loop handles scalars and tuples only.
    """
    load, store, tup, disp, dot = vec.load, vec.store, vec.tup, vec.disp, vec.dot
    F = wendland_c2_F
    ACTIVE = _always if active is None else active
    DIM = vec.DIM
    COINCIDENT = bool(coincident)

    def gather(i, P, O):
        x, nbr = P.x, P.nbr
        length, per = tup(P.length), tup(P.per)
        h, norm, R2 = P.h, P.kernel_norm, P.R2
        xi = load(x, i)
        c, acc = init(i, P)
        for k in range(P.nnbr[i] if ACTIVE(i, P) else 0):
            j = nbr[i, k]
            x_ji = disp(xi, load(x, j), length, per)
            r2 = dot(x_ji, x_ji)
            if r2 >= R2:
                continue
            if not COINCIDENT and r2 == 0.0:   # coincident particles: no direction, skip
                continue
            r = math.sqrt(r2)
            acc = pair(c, acc, j, x_ji, r2, r, F(r, h, norm), P)
        finish(i, c, acc, P, O)

    def gather_rows(i, P, O, S):
        xr, jr = S                  # (DIM + 1, cap): x_ji and r^2 of the kept entries; j
        x, nbr = P.x, P.nbr
        length, per = tup(P.length), tup(P.per)
        h, norm, R2 = P.h, P.kernel_norm, P.R2
        xi = load(x, i)
        c, acc = init(i, P)
        m = 0
        for k in range(P.nnbr[i] if ACTIVE(i, P) else 0):
            j = nb.uint32(nbr[i, k])    # unsigned: no negative-index wraparound on each load
            x_ji = disp(xi, load(x, j), length, per)
            r2 = dot(x_ji, x_ji)
            store(xr, m, x_ji)
            xr[DIM, m] = r2
            jr[m] = j
            m += (r2 < R2) & (COINCIDENT | (r2 != 0.0))
        for q in range(m):
            r2 = xr[DIM, q]
            r = math.sqrt(r2)
            acc = pair(c, acc, jr[q], load(xr, q), r2, r, F(r, h, norm), P)
        finish(i, c, acc, P, O)

    @inline
    def alloc(cap):
        return np.empty((DIM + 1, cap)), np.empty(cap, dtype=np.uint32)

    gather.__qualname__ = f"pair_gather[{stage}]"
    gather_rows.__qualname__ = f"pair_gather_rows[{stage}]"
    b = body(spec, stage, fastmath=True)(gather)
    b.rows = Rows(gather_rows, alloc)
    return b
