"""CPU backend: runs a per-particle body over all particles with Numba ``prange``.

A body is an njit function ``body(i, P, O)`` that reads the namedtuple of inputs ``P``, gathers
over particle i's neighbours and writes particle i's outputs in ``O`` once.  No atomics, one
writer per output slot, a fixed neighbour order: the result is bitwise the same for any number
of threads.
"""

from __future__ import annotations

from functools import lru_cache

import numba as nb


@lru_cache(maxsize=None)
def launcher(body):
    """Parallel loop ``for i in prange(n): body(i, P, O)`` (compiled once per body, cached)."""

    @nb.njit(parallel=True, cache=True)
    def run(n, P, O):
        for i in nb.prange(n):
            body(i, P, O)

    return run


def launch(body, n, P, O):
    launcher(body)(n, P, O)


def set_threads(n: int) -> int:
    """Use ``n`` threads (0: all available); returns the number in use."""
    if n <= 0:
        n = nb.config.NUMBA_NUM_THREADS
    nb.set_num_threads(min(n, nb.config.NUMBA_NUM_THREADS))
    return nb.get_num_threads()
