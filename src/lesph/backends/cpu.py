"""CPU backend: bodies run in a Numba ``prange`` loop over particles, arrays are NumPy arrays.

A body ``body(i, P, O)`` (:mod:`lesph.gather`) writes particle i's outputs once, with no
atomics and a fixed neighbour order: the result is bitwise the same for any number of threads.

Caching.  Bodies are made by factories (one per dimension and term mask), so the launcher that
calls a body is a closure.  Numba's own cache keys a closure by pickling its cell contents,
which include a random per-process dispatcher id, so it would recompile in every process.  The
launcher therefore gets a cache keyed by the body's specialisation key plus a hash of the
package's source files (so that editing any physics term invalidates it; Numba's own stamp only
covers the launcher's file).
"""

from __future__ import annotations

import hashlib
import time
from functools import lru_cache
from pathlib import Path

import numba as nb
import numpy as np
from numba.core.caching import FunctionCache, IndexDataCacheFile

from ..exactsum import exact_sum
from ..neighbours import cell_coordinate, cell_index
from .base import Backend


def _source_hash() -> str:
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


SOURCE_HASH = _source_hash()

# LLVM fast-math flags for the bodies: signed zeros ignored, fused multiply-add, reciprocal
# approximations, and reassociation, which lets LLVM vectorise the neighbour loops (a sum over
# j becomes interleaved partial sums, with gathers; see benchmarks/README.md).  Results stay
# bitwise independent of the thread count and run to run: the order of particle i's sum is
# fixed at compile time by the loop's shape and i's neighbour count, never by which thread
# runs i or how the range is chunked (the prange loop calls the body once per i and is not
# itself vectorised: it contains the neighbour loop).  What reassociation gives up is the
# operation order as written: pair terms antisymmetric as formulas are antisymmetric to
# round-off, not bitwise.
FASTMATH = {"nsz", "contract", "arcp", "afn", "reassoc"}


class _KeyedCache(FunctionCache):
    """Numba function cache whose index key is an explicit, process-independent string, with
    index and data files of its own per key (every launcher is the same closure, so by default
    all would share one index file, which processes compiling different bodies at the same time
    overwrite in turn)."""

    def __init__(self, py_func, key: str):
        super().__init__(py_func)
        self._digest = hashlib.sha256(key.encode()).hexdigest()
        self._cache_file = IndexDataCacheFile(
            cache_path=self._cache_path,
            filename_base=f"{self._impl.filename_base}-{self._digest[:20]}",
            source_stamp=self._impl.locator.get_source_stamp())

    def _index_key(self, sig, codegen):
        return (sig, codegen.magic_tuple(), (self._digest, SOURCE_HASH))

    # The index pickles argument types (our namedtuple classes) by reference; an index written
    # by another version of lesph may name a class that no longer exists.  Numba lets that
    # error escape, so a stale index is treated as a miss and replaced.
    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception:
            self._drop_index()
            return None

    def save_overload(self, sig, data):
        try:
            super().save_overload(sig, data)
        except Exception:
            self._drop_index()
            super().save_overload(sig, data)

    def _drop_index(self):
        try:
            Path(self._cache_file._index_path).unlink(missing_ok=True)
        except (AttributeError, OSError):
            pass


def cache_dir() -> Path:
    """The directory of the launchers' disk cache (beside this file, or NUMBA_CACHE_DIR)."""
    return Path(_KeyedCache(cache_dir, "")._cache_path)


# particles per chunk of a pair gather's launcher: the row buffers are allocated once per chunk
ROW_CHUNK = 256


@lru_cache(maxsize=None)
def launcher(body):
    """Parallel loop ``for i in prange(n): body(i, P, O)``, compiled once per body and cached
    on disk.  A pair gather runs in its row-buffer form (:class:`lesph.gather.Rows`): the
    parallel loop is over chunks of ROW_CHUNK particles, each allocating its row buffers once
    (bodies never allocate).  Either way particle i's result depends on i's row alone, not on
    the chunk or the thread that runs it.

    The body is compiled as an ordinary njit function, not inlined at IR level (Numba 0.6x
    loses the writes of an ``inline="always"`` body called from a ``prange`` loop with tuple
    arguments; LLVM inlines it anyway), and compiled without Numba's runtime (``_nrt=False``:
    no reference counting, so a body cannot allocate) and with NumPy's error model (no
    zero-division check, x/0 is inf or nan, which the health check reports): the reference
    counts of the input tuples' arrays at each inlined call and the checks' exception exits
    would otherwise sit in the pair loops and keep them from being vectorised."""
    f = nb.njit(fastmath=FASTMATH if body.fastmath else False, _nrt=False,
                error_model="numpy")(body.py_func if body.rows is None else body.rows.func)
    if body.rows is None:
        def run(n, P, O):
            for i in nb.prange(n):
                f(i, P, O)
    else:
        alloc = body.rows.alloc
        chunk = ROW_CHUNK

        def run(n, P, O):
            cap = P.nbr.shape[1]
            for t in nb.prange((n + chunk - 1) // chunk):
                S = alloc(cap)
                for i in range(t * chunk, min(n, (t + 1) * chunk)):
                    f(i, P, O, S)

    d = nb.njit(parallel=True)(run)
    d._cache = _KeyedCache(run, body.key)
    return d


@nb.njit(cache=True)
def counting_sort_cells(x, lo, inv_cs, nc, key):
    """Counting sort of particles by cell (O(n), serial), each cell's particles then in
    increasing ``key`` (insertion sort: a cell holds a few tens).  Returns (order, cell_start,
    coords)."""
    dim, n = x.shape
    coords = np.empty((dim, n), dtype=np.int64)
    for i in range(n):
        for a in range(dim):
            coords[a, i] = cell_coordinate(x[a, i], lo[a], inv_cs[a], nc[a])
    ncell = 1
    for a in range(dim):
        ncell *= nc[a]
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        cell[i] = cell_index(coords[0, i], coords[1, i], coords[dim - 1, i] if dim == 3 else 0,
                             nc[0], nc[1])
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
    for c in range(ncell):
        a = cell_start[c]
        for s in range(a + 1, cell_start[c + 1]):
            v = order[s]
            k = s - 1
            while k >= a and key[order[k]] > key[v]:
                order[k + 1] = order[k]
                k -= 1
            order[k + 1] = v
    return order, cell_start, coords


class CpuBackend(Backend):
    """NumPy arrays on the host; bodies in ``prange`` loops on ``threads`` Numba threads.

    The thread count is Numba's process-wide setting: two CPU backends in one process share it
    (``threads=None`` leaves it as it is).
    """

    name = "cpu"

    def __init__(self, threads: int | None = 0):
        super().__init__()
        self.threads = nb.get_num_threads() if threads is None else self.set_threads(threads)

    def set_threads(self, n: int) -> int:
        """Run on ``n`` threads (0: every one Numba may use).  A count above Numba's limit
        (the machine's cores, or NUMBA_NUM_THREADS) is refused rather than capped, so that the
        count recorded in params.toml is the count that ran."""
        top = nb.config.NUMBA_NUM_THREADS
        if n > top:
            from ..config import ConfigError
            raise ConfigError(f"numerics.threads = {n}: this machine runs at most {top} "
                              f"thread{'s' if top > 1 else ''} (its cores, or NUMBA_NUM_THREADS)"
                              f"; give 0 for all of them or a count up to {top}")
        nb.set_num_threads(top if n <= 0 else n)
        self.threads = nb.get_num_threads()
        return self.threads

    # arrays
    def empty(self, shape, dtype=np.float64):
        return np.empty(shape, dtype=dtype)

    def zeros(self, shape, dtype=np.float64):
        return np.zeros(shape, dtype=dtype)

    def copy(self, a):
        return np.array(a, copy=True)

    def copyto(self, dst, src) -> None:
        np.copyto(dst, src)

    def permute(self, a, order):
        # take along the particle axis: the same values as a[..., order], 7x faster on a
        # (dim, n) array (fancy indexing with an ellipsis takes NumPy's general path)
        return np.take(a, order, axis=-1)

    def to_device(self, a):
        return np.ascontiguousarray(a)

    def to_host(self, a):
        return np.asarray(a)

    def constant(self, a):
        return np.ascontiguousarray(a)

    def arange(self, n):
        return np.arange(n, dtype=np.int64)

    # kernels; the launch is synchronous, so the wall clock times it
    def launch(self, body, n, P, O) -> None:
        t0 = time.perf_counter()
        launcher(body)(n, P, O)
        self.stage_seconds[body.stage] = (self.stage_seconds.get(body.stage, 0.0)
                                          + time.perf_counter() - t0)

    # reductions: floating-point sums exact and rounded once (lesph.exactsum), so that they do
    # not depend on the order of the particles, the thread count or the process count
    def sum(self, a, axis=None):
        a = np.asarray(a)
        if a.dtype.kind != "f":
            return np.sum(a, axis=axis)
        return exact_sum(a.reshape(-1) if axis is None else np.moveaxis(a, axis, -1))

    def max(self, a) -> float:
        return float(np.max(a)) if np.size(a) else -np.inf

    def min(self, a) -> float:
        return float(np.min(a)) if np.size(a) else np.inf

    def max_norm(self, v) -> float:
        return float(np.sqrt((v * v).sum(axis=0)).max()) if v.shape[-1] else 0.0

    # cells
    def sort_cells(self, x, lo, inv_cs, nc, key=None):
        return counting_sort_cells(x, lo, inv_cs, nc,
                                   np.arange(x.shape[1], dtype=np.int64) if key is None else key)
