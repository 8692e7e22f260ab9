"""The CPU form of the pair gathers (:class:`lesph.gather.Rows`, row buffers compacted to R and
a vectorised pair loop) against the one-loop skeleton the GPU runs, compiled here for the CPU
in a plain loop: the same sums to round-off, on periodic and walled boxes, coincident
particles included."""

import numba as nb
import numpy as np
import pytest

from lesph.backends.cpu import FASTMATH
from lesph.domain import Box
from lesph.neighbours import NeighbourList
from lesph.operators import CorrectionIn, CorrectionOut, _correction_body, geometry
from helpers import BE


def one_loop(body):
    """The body's one-loop form (``py_func``) over i = 0..n-1, compiled for the CPU."""
    f = nb.njit(fastmath=FASTMATH if body.fastmath else False)(body.py_func)

    @nb.njit
    def run(n, P, O):
        for i in range(n):
            f(i, P, O)
    return run


@pytest.mark.parametrize("dim", [2, 3])
def test_pair_gather_rows_equal_the_one_loop_sum(dim):
    box = (Box((0.0, 0.0), (1.0, 0.7), (True, True)) if dim == 2 else
           Box((0.0, 0.0, 0.0), (1.0, 0.8, 0.9), (False, True, False)))
    rng = np.random.default_rng(4)
    n = 900 if dim == 2 else 1500
    x = rng.uniform(0, 1, (dim, n)) * box.length[:, None]
    x[:, 1] = x[:, 0]                              # a coincident pair
    h = 0.04 if dim == 2 else 0.07
    nl = NeighbourList(box, 2 * h, 0.3 * h, BE)
    nl.build(x)
    V = rng.uniform(0.5, 1.5, n) / n
    body = _correction_body(dim)
    P = CorrectionIn(*geometry(x, nl, h), V)
    got = CorrectionOut(np.empty((dim * dim, n)))
    ref = CorrectionOut(np.empty((dim * dim, n)))
    BE.launch(body, n, P, got)
    one_loop(body)(n, P, ref)
    scale = np.abs(ref.B).max()
    assert np.abs(got.B - ref.B).max() <= 1e-13 * scale
    assert not np.array_equal(got.B, np.zeros_like(got.B))
