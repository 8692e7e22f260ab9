"""The pair-gather skeleton: every neighbour inside R is visited once, coincident particles as
asked, and bodies are registered by specialisation."""

from collections import namedtuple

import numpy as np

from lesph import gather
from lesph.gather import inline, pair_gather
from lesph.neighbours import NeighbourList
from lesph.operators import geometry
from lesph.vec import vector_ops
from helpers import BE, periodic_box

CountIn = gather.inputs("CountIn", "", __name__)
CountOut = namedtuple("CountOut", "n r2")


def counting_body(coincident):
    @inline
    def init(i, P):
        return 0, (0, 0.0)

    @inline
    def pair(c, acc, j, x_ji, r2, r, F, P):
        return (acc[0] + 1, acc[1] + r2)

    @inline
    def finish(i, c, acc, P, O):
        O.n[i] = acc[0]
        O.r2[i] = acc[1]

    return pair_gather(vector_ops(2), init, pair, finish, "test.count",
                       f"coincident={coincident}", coincident=coincident)


def test_pairs_inside_R_and_coincident_particles():
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, (2, 400))
    x[:, 1] = x[:, 0]                                 # a coincident pair
    h = 0.05
    nl = NeighbourList(periodic_box(), 2 * h, 0.3 * h, BE)
    nl.build(x)
    d = x[:, None, :] - x[:, :, None]
    d -= np.round(d)
    r2 = (d * d).sum(axis=0)
    inside = (r2 < (2 * h) ** 2) & ~np.eye(400, dtype=bool)
    for coincident in (True, False):
        out = CountOut(np.empty(400, dtype=np.int64), np.empty(400))
        BE.launch(counting_body(coincident), 400, CountIn(*geometry(x, nl, h)), out)
        want = inside & ((r2 > 0) | coincident)
        assert np.array_equal(out.n, want.sum(axis=1))
        assert np.allclose(out.r2, np.where(want, r2, 0.0).sum(axis=1), rtol=1e-13)
    assert out.n[0] == inside[0].sum() - 1           # without coincident: j = 1 is skipped


def test_bodies_are_registered_by_key():
    b = counting_body(True)
    assert gather.REGISTRY[b.key] is b and b.stage == "test.count" and b.fastmath
    assert counting_body(False).key != b.key
