"""lesph.exactsum: sums exactly rounded (against math.fsum, which is), and independent of the
order of the values and of how they are split into partial accumulators."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lesph.exactsum import CHUNK, FLUSH, accumulate, combine, exact_sum, to_float


def wide(rng, n):
    """Values over the whole exponent range, signs mixed, with cancellation."""
    return rng.normal(0, 1, n) * 10.0 ** rng.integers(-300, 300, n)


@pytest.mark.parametrize("seed", range(4))
def test_equals_fsum_and_ignores_order_and_splits(seed):
    rng = np.random.default_rng(seed)
    a = wide(rng, 3 * CHUNK + 17)
    ref = math.fsum(a)
    assert exact_sum(a) == ref
    assert exact_sum(a[rng.permutation(a.size)]) == ref
    parts = np.array_split(a[rng.permutation(a.size)], 5)
    assert to_float(combine([accumulate(p) for p in parts])) == ref


@pytest.mark.parametrize("seed", range(3))
def test_accumulators_added_as_integers_round_exactly(seed):
    """Accumulators summed limb by limb without carrying (as MPI's Allreduce of the ranks'
    partial accumulators does) still round to the exact sum; negative totals included."""
    rng = np.random.default_rng(seed)
    parts = [wide(rng, 1000) - (seed * 1e3 if k == 0 else 0.0) for k in range(7)]
    raw = np.sum([accumulate(p) for p in parts], axis=0)
    assert (raw[:-3] >= 1 << 32).any() or (raw[:-3] < 0).any() or seed > 0
    assert to_float(raw) == math.fsum(np.concatenate(parts))
    rows = rng.normal(size=(4, 3, 500))                  # stacks of accumulators, rows per part
    raw = np.sum([accumulate(r) for r in rows], axis=0)
    assert to_float(raw).tolist() == [math.fsum(rows[:, k].ravel()) for k in range(3)]


def test_many_values_of_one_exponent_flush_without_overflow():
    """More than FLUSH values of the largest mantissa in one exponent bin."""
    a = np.full(5 * FLUSH + 3, np.nextafter(2.0, 0.0))
    assert exact_sum(a) == math.fsum(a)
    b = np.concatenate([a, -a[:-1]])
    assert exact_sum(b) == math.fsum(b)


def test_rows_and_strided_views():
    rng = np.random.default_rng(7)
    a = rng.normal(size=(3, 1001))
    assert exact_sum(a).tolist() == [math.fsum(r) for r in a]
    t = np.ascontiguousarray(a.T)                      # (1001, 3): sum over axis 0 via a view
    assert exact_sum(t.T).tolist() == exact_sum(a).tolist()
    assert exact_sum(a[:, ::3]).tolist() == [math.fsum(r) for r in a[:, ::3]]


def test_special_values():
    tiny = 5e-324
    assert exact_sum(np.array([tiny, tiny, 2 * tiny])) == 4 * tiny          # subnormals
    assert exact_sum(np.array([1e308, 1e308, -1e308])) == 1e308        # no overflow inside
    assert exact_sum(np.array([1e308, 1e308])) == math.inf             # overflow of the total
    assert exact_sum(np.array([-1e308, -1e308])) == -math.inf
    assert exact_sum(np.array([np.inf, 1.0])) == math.inf
    assert exact_sum(np.array([-np.inf, 1.0])) == -math.inf
    assert math.isnan(exact_sum(np.array([np.inf, -np.inf])))
    assert math.isnan(exact_sum(np.array([1.0, np.nan])))
    assert exact_sum(np.zeros(0)) == 0.0
    assert exact_sum(np.array([-0.0])) == 0.0
    assert exact_sum(np.array([0.1] * 10)) == math.fsum([0.1] * 10) != sum([0.1] * 10)
