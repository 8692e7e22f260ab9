"""The block decomposition without MPI: each rank's halo holds every particle its owned
particles can meet before the next migration, the neighbour relation is symmetric, and bad
splits are refused (lesph.parallel.decomposition)."""

from __future__ import annotations

import numpy as np
import pytest

from lesph.domain import Box
from lesph.neighbours import NeighbourList
from lesph.parallel.decomposition import Decomposition, DecompositionError

from helpers import BE


class FakeComm:
    """Rank ``rank`` of a grid of ``dims`` ranks (only what the constructor and the geometry
    use)."""

    parallel = True

    def __init__(self, rank, dims):
        self.rank, self.size, self._dims = rank, int(np.prod(dims)), list(dims)

    def dims(self, ndim):
        return self._dims


def decompositions(dims, L, rc, skin):
    dim = len(dims)
    box = Box((0.0,) * dim, (L,) * dim, (True,) * dim)
    nl = NeighbourList(box, rc - skin, skin, BE)
    return box, nl, [Decomposition(FakeComm(r, dims), BE, box, nl)
                     for r in range(int(np.prod(dims)))]


def distances(x, y, L):
    """Minimum-image distances between all pairs (an independent NumPy evaluation)."""
    d = x[:, :, None] - y[:, None, :]
    d -= L * np.round(d / L)
    return np.sqrt((d * d).sum(axis=0))


@pytest.mark.parametrize("dims", [(2, 1), (3, 1), (2, 2), (3, 2), (3, 1, 1), (2, 2, 2)])
def test_halo_holds_every_particle_within_reach(dims):
    rng = np.random.default_rng(len(dims) * 10 + dims[0])
    L, rc, skin = 1.0, 0.15, 0.02
    box, nl, parts = decompositions(dims, L, rc, skin)
    n = 1000 if len(dims) == 2 else 2000
    x = rng.uniform(0, L, (len(dims), n))
    cells = parts[0].cells(x)
    owner = parts[0].owner(cells)
    assert set(np.unique(owner)) <= set(range(len(parts)))
    D = parts[0].reach
    assert D >= 0.5 * rc - 1e-12          # cells of at least rc: D = (2 c - rc)/2 >= rc/2
    dist = distances(x, x, L)
    for r, dec in enumerate(parts):
        mine = owner == r
        halo = ~mine & dec.near(cells, r)
        # every particle within rc + 2D of an owned one (at the migration) is local to r
        reach = (dist[mine] < rc + 2 * D).any(axis=0)
        assert not (reach & ~mine & ~halo).any()
        # the ranks that send to r are r's neighbours, and r is theirs (symmetric)
        senders = set(np.unique(owner[halo]))
        assert senders <= set(dec.neighbours)
        for q in dec.neighbours:
            assert r in parts[q].neighbours


def test_blocks_share_the_cells_evenly_and_thin_splits_are_refused():
    _, nl, parts = decompositions((3, 1), 1.0, 0.15, 0.02)
    assert [list(p.starts[0]) for p in parts[:1]] == [[0, 2, 4, 6]]
    box = Box((0.0, 0.0), (1.0, 1.0), (True, True))
    nl = NeighbourList(box, 0.25, 0.05, BE)          # 3 cells per axis
    with pytest.raises(DecompositionError, match="only 3 cells"):
        Decomposition(FakeComm(0, (4, 1)), BE, box, nl)
    with pytest.raises(DecompositionError, match="neighbour_skin > 0"):
        Decomposition(FakeComm(0, (2, 1)), BE, box, NeighbourList(box, 0.25, 0.0, BE))


def test_pack_round_trip_keeps_ids_bitwise():
    _, _, parts = decompositions((2, 1), 1.0, 0.15, 0.02)
    rng = np.random.default_rng(3)
    a = {"x": rng.normal(size=(2, 7)), "id": rng.integers(-2**62, 2**62, 7),
         "rho": rng.normal(size=7)}
    mat, layout = parts[0]._pack(a, np.array([4, 0, 6]))
    back = parts[0]._unpack(mat, layout)
    for k in a:
        assert back[k].dtype == a[k].dtype
        assert np.array_equal(back[k], a[k][..., [4, 0, 6]])
