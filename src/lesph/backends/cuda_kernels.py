"""The CUDA backend's own kernels: fixed-order reductions, the cell sort, gathers by a
permutation, fills.  (The physics kernels are made from bodies in :mod:`lesph.backends.cuda`.)

Everything here is deterministic: reductions combine in a tree whose shape depends only on the
array's length and the launch configuration (never on scheduling), and the cell sort uses
integer atomics only for counts and slots, then orders every cell's particles by index, so
that ``order`` and ``cell_start`` equal the CPU backend's counting sort exactly.

This module imports numba.cuda; it is imported only when a CUDA backend is made.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numba as nb
from numba import cuda

from ..neighbours import cell_coordinate, cell_index

# integer identities of max and min (accumulators are int64)
_INT_LO = -(2 ** 62)
_INT_HI = 2 ** 62


@nb.njit(inline="always")
def _sum(a, b):
    return a + b


@nb.njit(inline="always")
def _max(a, b):
    # NaN propagates, as in NumPy's max
    if a != a:
        return a
    if b != b:
        return b
    return a if a >= b else b


@nb.njit(inline="always")
def _min(a, b):
    if a != a:
        return a
    if b != b:
        return b
    return a if a <= b else b


COMBINE = {"sum": _sum, "max": _max, "min": _min}


def identity(op: str, integer: bool):
    """The neutral element of op for float64 or int64 accumulators."""
    if op == "sum":
        return 0 if integer else 0.0
    if op == "max":
        return _INT_LO if integer else -math.inf
    return _INT_HI if integer else math.inf


@lru_cache(maxsize=None)
def reduce_kernel(op: str, integer: bool, T: int, ITEMS: int):
    """Kernel reducing m strided sequences at once: sequence q is a[q*sq + j*sj], j < L.

    Launch grid (nb, m), T threads: block (b, q) reduces j in [b*T*ITEMS, (b+1)*T*ITEMS),
    thread t first combining j = b*T*ITEMS + t + k*T for k = 0 .. ITEMS-1 in that order, then the
    T partials in a shared-memory tree (s = T/2, T/4, ..., 1); out[q*nb + b] is the block's
    result.  T must be a power of two.
    """
    combine = COMBINE[op]
    ident = identity(op, integer)
    dtype = nb.int64 if integer else nb.float64
    CH = T * ITEMS

    def kernel(a, L, sq, sj, nblocks, out):
        sh = cuda.shared.array(T, dtype)
        t = cuda.threadIdx.x
        b = cuda.blockIdx.x
        q = cuda.blockIdx.y
        acc = ident
        j = b * CH + t
        for _ in range(ITEMS):
            if j < L:
                acc = combine(acc, a[q * sq + j * sj])
            j += T
        sh[t] = acc
        cuda.syncthreads()
        s = T // 2
        while s > 0:
            if t < s:
                sh[t] = combine(sh[t], sh[t + s])
            cuda.syncthreads()
            s //= 2
        if t == 0:
            out[q * nblocks + b] = sh[0]

    kernel.__qualname__ = f"reduce[{op},{'int' if integer else 'float'}]"
    return cuda.jit(kernel)


@lru_cache(maxsize=None)
def norm_kernel(DIM: int):
    """out[i] = |v[:, i]| (sum over a in order, then sqrt)."""

    def kernel(v, n, out):
        i = cuda.grid(1)
        stride = cuda.gridsize(1)
        while i < n:
            s = 0.0
            for a in range(DIM):
                s += v[a, i] * v[a, i]
            out[i] = math.sqrt(s)
            i += stride

    return cuda.jit(kernel)


@cuda.jit
def fill_kernel(a, n, value, step):
    """a[i] = value + step i, i < n (a flat): a fill (step 0) or a range (value 0, step 1)."""
    i = cuda.grid(1)
    stride = cuda.gridsize(1)
    while i < n:
        a[i] = value + step * i
        i += stride


@cuda.jit
def permute_kernel(a, order, rows, n, out):
    """out[r, k] = a[r, order[k]] for r < rows, k < n (2-D views)."""
    k = cuda.grid(1)
    stride = cuda.gridsize(1)
    while k < n:
        src = order[k]
        for r in range(rows):
            out[r, k] = a[r, src]
        k += stride


@lru_cache(maxsize=None)
def cell_kernel(DIM: int):
    """coords[:, i] and cell[i] of every particle (the functions of lesph.neighbours), and the
    particle count of every cell (integer atomics: the counts do not depend on the order)."""

    def kernel(x, lo, inv_cs, nc, n, coords, cell, count):
        i = cuda.grid(1)
        stride = cuda.gridsize(1)
        while i < n:
            for a in range(DIM):
                coords[a, i] = cell_coordinate(x[a, i], lo[a], inv_cs[a], nc[a])
            cz = coords[DIM - 1, i] if DIM == 3 else 0
            c = cell_index(coords[0, i], coords[1, i], cz, nc[0], nc[1])
            cell[i] = c
            cuda.atomic.add(count, c, 1)
            i += stride

    return cuda.jit(kernel)


@lru_cache(maxsize=None)
def scan_kernel(T: int):
    """Exclusive prefix sum of count (ncell) into start (ncell + 1), in one block of T
    threads: thread t sums a contiguous chunk, thread 0 scans the T chunk sums, every thread
    then writes its chunk's offsets."""

    def kernel(count, ncell, start):
        sh = cuda.shared.array(T, nb.int64)
        t = cuda.threadIdx.x
        per = (ncell + T - 1) // T
        a = t * per
        b = min(a + per, ncell)
        s = 0
        for c in range(a, b):
            s += count[c]
        sh[t] = s
        cuda.syncthreads()
        if t == 0:
            run = 0
            for k in range(T):
                v = sh[k]
                sh[k] = run
                run += v
            start[ncell] = run
        cuda.syncthreads()
        run = sh[t]
        for c in range(a, b):
            start[c] = run
            run += count[c]

    return cuda.jit(kernel)


@cuda.jit
def scatter_kernel(cell, n, fill, order):
    """order[slot] = i, each particle into a free slot of its cell (atomic slot counter: the
    slots are the cell's range, their assignment order is fixed afterwards by sort_cells)."""
    i = cuda.grid(1)
    stride = cuda.gridsize(1)
    while i < n:
        s = cuda.atomic.add(fill, cell[i], 1)
        order[s] = i
        i += stride


@cuda.jit
def sort_cells_kernel(start, ncell, key, order):
    """Each cell's slice of order sorted by key (insertion sort: a cell holds a few tens of
    particles), which makes the order within a cell independent of the atomic scatter and
    equal to the CPU's.  The loop is the CPU counting sort's (backends/cpu.py) written again:
    a shared njit function cannot take the device arrays of numba-cuda's simulator, which CI
    runs this kernel on."""
    c = cuda.grid(1)
    stride = cuda.gridsize(1)
    while c < ncell:
        a = start[c]
        b = start[c + 1]
        for s in range(a + 1, b):
            v = order[s]
            k = s - 1
            while k >= a and key[order[k]] > key[v]:
                order[k + 1] = order[k]
                k -= 1
            order[k + 1] = v
        c += stride


def launch_signatures(reduce_threads=256, reduce_items=16, scan_threads=1024):
    """(name, Python kernel function, argument types) of every kernel above as the backend
    launches it (its dtypes and layouts), for the PTX check of the test suite."""
    from numba import types as t
    f64, i64, i32, i8 = t.float64, t.int64, t.int32, t.int8
    v = lambda dt: t.Array(dt, 1, "C")
    m = lambda dt: t.Array(dt, 2, "C")
    out = []
    for op in ("sum", "max", "min"):
        for integer, dt in ((False, f64), (True, i8), (True, i32), (True, i64)):
            if op == "sum" and integer:
                continue
            acc = i64 if integer else f64
            out.append((f"reduce[{op},{dt}]", reduce_kernel(op, integer, reduce_threads,
                                                          reduce_items).py_func,
                        (v(dt), i64, i64, i64, i64, v(acc))))
    for dim in (2, 3):
        out.append((f"norm[{dim}]", norm_kernel(dim).py_func, (m(f64), i64, v(f64))))
        out.append((f"cell[{dim}]", cell_kernel(dim).py_func,
                    (m(f64), v(f64), v(f64), v(i64), i64, m(i64), v(i64), v(i64))))
    for dt in (f64, i64, i32):
        out.append((f"fill[{dt}]", fill_kernel.py_func, (v(dt), i64, i64, i64)))
        out.append((f"permute[{dt}]", permute_kernel.py_func, (m(dt), v(i64), i64, i64, m(dt))))
    out += [("scan", scan_kernel(scan_threads).py_func, (v(i64), i64, v(i64))),
            ("scatter", scatter_kernel.py_func, (v(i64), i64, v(i64), v(i64))),
            ("sort_cells", sort_cells_kernel.py_func, (v(i64), i64, v(i64), v(i64)))]
    return out
