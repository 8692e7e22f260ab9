"""CPU backend: runs a per-particle body over all particles with Numba ``prange``.

A body is an njit function ``body(i, P, O)`` that reads the namedtuple of inputs ``P``, gathers
over particle i's neighbours and writes particle i's outputs in ``O`` once.  No atomics, one
writer per output slot, a fixed neighbour order: the result is bitwise the same for any number
of threads.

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
from numba.core.caching import FunctionCache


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
    """Numba function cache whose index key is an explicit, process-independent string."""

    def __init__(self, py_func, key: str):
        super().__init__(py_func)
        self._lesph_key = key

    def _index_key(self, sig, codegen):
        digest = hashlib.sha256(self._lesph_key.encode()).hexdigest()
        return (sig, codegen.magic_tuple(), (digest, SOURCE_HASH))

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


def body(spec: str = ""):
    """Decorator for per-particle bodies; ``spec`` names the factory specialisation (e.g. DIM).

    Bodies are not inlined: Numba 0.6x loses the writes of an ``inline="always"`` body called
    from a ``prange`` loop with tuple arguments.
    """
    def deco(f):
        d = nb.njit(fastmath=FASTMATH)(f)
        d.lesph_key = f"{f.__module__}.{f.__qualname__}|{spec}"
        # stage name for timings: module and factory, e.g. "les_passes.pass1_body"
        d.lesph_stage = f"{f.__module__.rsplit('.', 1)[-1]}.{f.__qualname__.split('.')[0]}"
        return d
    return deco


@lru_cache(maxsize=None)
def launcher(body):
    """Parallel loop ``for i in prange(n): body(i, P, O)``, compiled once per body and cached
    on disk."""

    def run(n, P, O):
        for i in nb.prange(n):
            body(i, P, O)

    d = nb.njit(parallel=True)(run)
    d._cache = _KeyedCache(run, body.lesph_key)
    return d


# wall seconds spent in each stage (body factory), accumulated by launch: the per-stage
# breakdown of ``lesph bench`` (a clock read per launch, a few per right-hand side)
STAGE_SECONDS: dict[str, float] = {}


def launch(body, n, P, O):
    t0 = time.perf_counter()
    launcher(body)(n, P, O)
    STAGE_SECONDS[body.lesph_stage] = (STAGE_SECONDS.get(body.lesph_stage, 0.0)
                                       + time.perf_counter() - t0)


def set_threads(n: int) -> int:
    """Use ``n`` threads (0: all available); returns the number in use."""
    if n <= 0:
        n = nb.config.NUMBA_NUM_THREADS
    nb.set_num_threads(min(n, nb.config.NUMBA_NUM_THREADS))
    return nb.get_num_threads()
