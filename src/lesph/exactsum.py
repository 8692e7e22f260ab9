"""Exact, order-independent sums of float64 values: the global sums of a run (energies,
momentum, the budget powers, enstrophy) are the same bits however the particles are ordered,
threaded or split between processes.

Each value v = M 2^e (M a 53-bit integer) is added, as integers, into a fixed-point accumulator
of ``LIMBS`` int64 limbs of 32 bits each that covers every finite double (2^-1126 .. 2^1088
with carry room), by way of one integer bin per exponent.  Integer addition is associative, so partial accumulators (per thread chunk,
per process) combine exactly in any order; the total is rounded to the nearest double once, at
the end (:func:`to_float`, Python's exactly rounded int / int division).  NaN and infinities
are counted beside the limbs and give NaN, +inf or -inf as IEEE addition would.

This is the idea of exact accumulation (Kulisch's long accumulator; Demmel & Nguyen, "Parallel
reproducible summation", IEEE Trans. Comput. 64, 2015, for the reproducibility argument).
Cost: 2-4 ns per value on one core, 1-2 ns on two (NumPy's pairwise sum: 0.3-0.5 ns).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

BITS = 32
MASK = (1 << BITS) - 1
BIAS = 1126            # 2^-BIAS is limb 0's unit: below the smallest subnormal's mantissa unit
LIMBS = 72             # 72 * 32 = 2304 bits: the largest double plus 2^63 of carry room
NAN, POS_INF, NEG_INF = LIMBS, LIMBS + 1, LIMBS + 2
WIDTH = LIMBS + 3      # the limbs, then the counts of NaN, +inf and -inf
CHUNK = 1 << 16        # values per thread chunk (far below the 2^30 a limb can take)


FLUSH = 1 << 10        # values between flushes of the exponent bins (each stays < 2^63)


@nb.njit(cache=True, inline="always")
def _limb_add(acc, r, m, e):
    """acc[r] += m 2^(e - 1075) exactly, for an integer |m| < 2^63 (the unit of a double's
    53-bit mantissa at biased exponent e); each limb takes at most two 32-bit parts."""
    neg = m < 0
    if neg:
        m = -m
    p = e - 1075 + BIAS
    k = p >> 5
    s = p & 31
    lo = (m & MASK) << s                    # < 2^63
    hi = (m >> BITS) << s                   # < 2^62
    a0 = lo & MASK
    a1 = (lo >> BITS) + (hi & MASK)
    a2 = hi >> BITS
    if neg:
        acc[r, k] -= a0
        acc[r, k + 1] -= a1
        acc[r, k + 2] -= a2
    else:
        acc[r, k] += a0
        acc[r, k + 1] += a1
        acc[r, k + 2] += a2


@nb.njit(cache=True, inline="always")
def _flush(acc, r, bins, touched, nt):
    """Move the exponent bins named in touched[:nt] into the limbs of acc[r]; empty them."""
    for t in range(nt):
        e = touched[t]
        if bins[e] != 0:
            _limb_add(acc, r, bins[e], e)
            bins[e] = 0


@nb.njit(cache=True)
def _normalise(acc):
    """Carry every limb into [0, 2^32) (the top limb keeps the sign), in place."""
    for r in range(acc.shape[0]):
        for k in range(LIMBS - 1):
            c = acc[r, k] >> BITS               # floor division by 2^32
            acc[r, k] -= c << BITS
            acc[r, k + 1] += c


@nb.njit(cache=True, parallel=True)
def _accumulate(a):
    """Accumulator (rows, WIDTH) of the rows of a 2D int64 array of IEEE-754 bit patterns (any
    strides), summed along axis 1.

    Each value's signed 53-bit mantissa is first added, as an integer, into a bin of its
    exponent (at most FLUSH values per bin between flushes: < 2^63); the bins a chunk touched
    are then added into the limbs.  A physical field spans a few tens of exponents, so the
    limbs see a few tens of additions per FLUSH values."""
    rows, n = a.shape
    nchunk = (n + CHUNK - 1) // CHUNK
    part = np.zeros((nchunk, rows, WIDTH), dtype=np.int64)
    # one task per (chunk, row): the rows of a small array still go to different threads
    for task in nb.prange(nchunk * rows):
        c = task // rows
        r = task - c * rows
        p = part[c]
        bins = np.zeros(2048, dtype=np.int64)
        seen = np.zeros(2048, dtype=np.bool_)
        touched = np.empty(2048, dtype=np.int64)
        nt = 0
        count = 0
        for i in range(c * CHUNK, min(n, (c + 1) * CHUNK)):
            bits = a[r, i]
            e = (bits >> 52) & 0x7FF
            m = bits & 0xFFFFFFFFFFFFF
            if e == 0x7FF:                  # NaN or an infinity
                if m != 0:
                    p[r, NAN] += 1
                elif bits < 0:
                    p[r, NEG_INF] += 1
                else:
                    p[r, POS_INF] += 1
                continue
            if e == 0:                      # zero or subnormal: m 2^(1 - 1075)
                e = 1
            else:                           # (2^52 + m) 2^(e - 1075)
                m |= 0x10000000000000
            if bits < 0:
                m = -m
            if not seen[e]:
                seen[e] = True
                touched[nt] = e
                nt += 1
            bins[e] += m
            count += 1
            if count == FLUSH:
                _flush(p, r, bins, touched, nt)
                count = 0
        _flush(p, r, bins, touched, nt)
        _normalise(p[r:r + 1])
    out = np.zeros((rows, WIDTH), dtype=np.int64)
    for c in range(nchunk):                     # integer sums: exact in any order
        out += part[c]
    _normalise(out)
    return out


def accumulate(a) -> np.ndarray:
    """The exact accumulator of ``a`` summed over its last axis: shape a.shape[:-1] + (WIDTH,),
    int64, limbs normalised (so that up to 2^30 accumulators may be added as integers)."""
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 1:
        return _accumulate(a.view(np.int64).reshape(1, -1))[0]
    lead = a.shape[:-1]
    # the bits of the same memory (a dtype of the same size views any strides)
    rows = a.reshape(int(np.prod(lead)), a.shape[-1]).view(np.int64)
    return _accumulate(rows).reshape(lead + (WIDTH,))


def combine(accs) -> np.ndarray:
    """The accumulator of several accumulators' sums (exact)."""
    out = np.sum(np.asarray(accs, dtype=np.int64), axis=0)
    _normalise(out.reshape(-1, WIDTH))
    return out


def _round(acc) -> float:
    if acc[NAN] or (acc[POS_INF] and acc[NEG_INF]):
        return math.nan
    if acc[POS_INF]:
        return math.inf
    if acc[NEG_INF]:
        return -math.inf
    # carried into [0, 2^32) below the top limb (accumulators added as integers, e.g. over MPI
    # ranks, are not), those limbs' bytes, little-endian, are the integer's; the top limb keeps
    # the sign
    limbs = np.array(acc[:LIMBS], dtype=np.int64).reshape(1, LIMBS)
    _normalise(limbs)
    low = int.from_bytes(limbs[0, :LIMBS - 1].astype("<u4").tobytes(), "little")
    total = (int(limbs[0, LIMBS - 1]) << (BITS * (LIMBS - 1))) + low
    try:
        return total / (1 << BIAS)              # exactly rounded (CPython's int true division)
    except OverflowError:
        return math.inf if total > 0 else -math.inf


def to_float(acc):
    """The accumulated sum rounded to the nearest double: a float for one accumulator, an
    array for a stack of them."""
    acc = np.asarray(acc)
    if acc.ndim == 1:
        return _round(acc)
    flat = acc.reshape(-1, WIDTH)
    return np.array([_round(r) for r in flat]).reshape(acc.shape[:-1])


def exact_sum(a):
    """sum(a) over the last axis, exactly rounded and independent of the order of the values."""
    return to_float(accumulate(a))
