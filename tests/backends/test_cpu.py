"""The CPU backend: kernel cache, the cell sort, reductions, thread count."""

import os
import subprocess
import sys

import math

import numpy as np
import pytest

from lesph.backends import make
from helpers import BE

SNIPPET = """
import numpy as np
from lesph.backends import make
from lesph.domain import Box
from lesph.neighbours import NeighbourList
be = make("cpu", 1)
n = 20; dx = 1.0 / n
g = (np.arange(n) + 0.5) * dx
X, Y = np.meshgrid(g, g, indexing="ij")
x = np.vstack([X.ravel(), Y.ravel()])
nl = NeighbourList(Box((0.0, 0.0), (1.0, 1.0), (True, True)), 4 * dx, 0.0, be)
nl.build(x)
print(int(nl.count[0]))
"""


def test_stale_cache_index_is_replaced_not_fatal(tmp_path):
    """A launcher cache index that cannot be unpickled (e.g. written by another lesph version,
    naming a class that no longer exists) must be treated as a miss.  The kernels are cached in
    a private NUMBA_CACHE_DIR, so the test does not touch the real cache."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    run = lambda: subprocess.run([sys.executable, "-c", SNIPPET], capture_output=True, text=True,
                                 timeout=300, env=env)
    r = run()                                   # make sure the indexes exist
    assert r.returncode == 0 and int(r.stdout) > 40, r.stderr
    first = r.stdout
    # the launchers' indexes (the other cached functions take only arrays and scalars)
    indexes = [p for p in tmp_path.rglob("*.nbi") if "launcher" in p.name]
    assert indexes
    for index in indexes:
        index.write_bytes(b"\x80\x04not a pickle")
    r = run()
    assert r.returncode == 0 and r.stdout == first, r.stderr


def test_sort_cells_is_a_sort_by_cell_then_key():
    rng = np.random.default_rng(2)
    x = rng.uniform(0, 1, (3, 2000))
    lo, nc = np.zeros(3), np.array([5, 4, 3])
    order, cell_start, coords = BE.sort_cells(x, lo, nc / 1.0, nc)
    assert np.array_equal(coords, np.floor(x * nc[:, None]).astype(np.int64))
    cell = coords[0] + nc[0] * (coords[1] + nc[1] * coords[2])
    assert np.array_equal(order, np.argsort(cell, kind="stable"))
    assert np.array_equal(np.diff(cell_start), np.bincount(cell, minlength=nc.prod()))
    key = rng.permutation(2000).astype(np.int64)
    order_k, start_k, _ = BE.sort_cells(x, lo, nc / 1.0, nc, key)
    assert np.array_equal(order_k, np.lexsort((key, cell)))
    assert np.array_equal(start_k, cell_start)
    # the order depends on positions and keys only, not on how the particles are stored
    p = rng.permutation(2000)
    order_p, _, _ = BE.sort_cells(np.ascontiguousarray(x[:, p]), lo, nc / 1.0, nc, key[p])
    assert np.array_equal(key[p][order_p], key[order_k])


def test_reductions():
    a = np.random.default_rng(0).normal(size=(3, 1001))
    # sums exactly rounded (math.fsum is), hence independent of the order of the values
    assert BE.sum(a, axis=1).tolist() == [math.fsum(r) for r in a]
    assert BE.sum(a[:, ::-1], axis=1).tolist() == BE.sum(a, axis=1).tolist()
    assert BE.sum(a) == math.fsum(a.ravel()) and BE.sum(a.T, axis=0).tolist() == \
        BE.sum(a, axis=1).tolist()
    assert BE.max(a) == a.max() and BE.min(a) == a.min()
    assert BE.max_norm(a) == pytest.approx(np.sqrt((a * a).sum(axis=0)).max(), rel=1e-15)
    assert BE.max(np.empty(0)) == -np.inf and BE.max_norm(np.empty((2, 0))) == 0.0


def test_threads_and_unknown_backend():
    import numba
    be = make("cpu", 1)
    assert be.threads == 1 and numba.get_num_threads() == 1
    assert make("cpu", None).threads == 1          # None keeps the process's setting
    be.set_threads(0)
    assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
    with pytest.raises(ValueError, match="unknown backend 'opencl'; available: cpu, cuda"):
        make("opencl")


@pytest.mark.parametrize("threads", [1, 2])
def test_pointwise_values_do_not_depend_on_the_launch_length(threads):
    """A pointwise body gives particle i the same bits whatever the number of particles launched
    and however the loop is split between threads: the launcher's loop over i, vectorised by
    LLVM, has a scalar remainder, which must round m e(rho) (the energy sums' log and division)
    as the vector body does (under fast-math it did not: the last n mod 4 values differed,
    lesph.gather.Body).  Reference: each particle launched alone."""
    from lesph.backends.cpu import launcher
    from lesph.diagnostics import SumsIn, SumsOut, sums_body
    be = make("cpu", threads)
    rng = np.random.default_rng(3)
    N = 803
    u = rng.standard_normal((2, N))
    rho = 1.0 + 1e-3 * rng.standard_normal(N)
    m = 1.0 + 0.1 * rng.random(N)
    kind = np.zeros(N, dtype=np.int64)
    run = launcher(sums_body(2))

    def sums(lo, n):
        o = SumsOut(np.empty(n), np.empty(n), np.empty((2, n)), np.empty(n), np.empty(n))
        run(n, SumsIn(u[:, lo:lo + n].copy(), rho[lo:lo + n].copy(), m[lo:lo + n].copy(),
                      kind[lo:lo + n].copy(), 1.0, 10.0), o)
        return o

    alone = [sums(i, 1) for i in range(N)]
    for lo, n in ((0, N), (0, N - 1), (0, N - 2), (1, N - 1), (5, 400)):
        o = sums(lo, n)
        for f in ("ek", "ec", "u_norm", "mu_abs"):
            want = np.array([getattr(alone[lo + k], f)[0] for k in range(n)])
            assert getattr(o, f).tobytes() == want.tobytes(), (threads, lo, n, f)
    be.set_threads(0)
