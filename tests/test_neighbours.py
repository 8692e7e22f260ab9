import numpy as np
import pytest

from lesph.domain import Box
from lesph.neighbours import NeighbourList
from helpers import BE, periodic_box


def brute_pairs(x, box, rc):
    dim, n = x.shape
    L = box.length
    d = x[:, :, None] - x[:, None, :]
    for a in range(dim):
        if box.periodic[a]:
            d[a] -= L[a] * np.round(d[a] / L[a])
    r2 = (d * d).sum(axis=0)
    i, j = np.nonzero((r2 < rc * rc) & ~np.eye(n, dtype=bool))
    return set(zip(i.tolist(), j.tolist()))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_equals_brute_force_random_periodic(dim, seed):
    rng = np.random.default_rng(seed)
    L = 1.0
    n = 600 if dim == 2 else 1500
    x = rng.uniform(0, L, (dim, n))
    # particles exactly on the box faces and corners, and just inside them
    x[:, 0] = 0.0
    x[:, 1] = np.nextafter(L, 0)
    x[0, 2] = 0.0
    x[1, 3] = np.nextafter(L, 0)
    x[:, 4] = L                       # on the upper faces: wrapped to 0
    box = periodic_box(L, dim)
    box.wrap(x)
    assert np.all(x[:, 4] == 0.0)
    rc = 0.21
    nl = NeighbourList(box, rc, 0.0, BE)
    nl.build(x)
    assert nl.pairs() == brute_pairs(x, box, rc)


def test_mixed_periodicity_and_capacity_growth():
    rng = np.random.default_rng(5)
    box = Box((0.0, 0.0, 0.0), (1.0, 0.8, 0.9), (True, False, True))
    x = rng.uniform(0, 1, (3, 800)) * box.length[:, None]
    nl = NeighbourList(box, 0.25, 0.0, BE, cap=4)    # far too small: must grow, not truncate
    nl.build(x)
    assert nl.cap > 4
    assert nl.pairs() == brute_pairs(x, box, 0.25)


def test_skin_validity():
    rng = np.random.default_rng(1)
    box = periodic_box()
    x = rng.uniform(0, 1, (2, 300))
    nl = NeighbourList(box, 0.1, 0.02, BE)
    nl.build(x)
    assert nl.valid(x)
    y = x.copy()
    y[0, 7] += 0.0099                 # within skin/2
    box.wrap(y)
    assert nl.valid(y)
    # every pair within the radius at y is still in the table
    assert brute_pairs(y, box, 0.1) <= nl.pairs()
    y[0, 7] += 0.0002                 # beyond skin/2
    assert not nl.valid(y)
    nl0 = NeighbourList(box, 0.1, 0.0, BE)
    nl0.build(x)
    assert not nl0.valid(x)           # no skin: always rebuilt


def test_box_too_small_is_an_error():
    with pytest.raises(ValueError, match="shorter than 3 cutoffs"):
        NeighbourList(periodic_box(1.0), 0.4, 0.0, BE)
