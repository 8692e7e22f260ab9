"""Rectangular box with any subset of axes periodic: the minimum image and the periodic wrap.

Periodicity lives in the displacement (as in JAX-MD): pair terms never see ghost particles, they
see the minimum-image displacement :func:`minimum_image` (through ``lesph.vec`` ``disp``, the
neighbour build, the skin check and the MLS gridding).  Positions on a periodic axis are kept
in [lo, lo + L) by :func:`wrap_coordinate`, which maps a particle exactly on the upper face to
the lower face exactly once.  Both are scalar functions written once; the backends run them in
per-particle bodies (:func:`wrap_body`), and :meth:`Box.wrap` applies the same function to host
arrays.
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass
from functools import lru_cache

import numba as nb
import numpy as np

from .gather import body, inline


@inline
def minimum_image(d, length, periodic):
    """The minimum-image form of a coordinate difference d on an axis of the given length:
    d - length if d > length/2, d + length if d < -length/2 (periodic axes only), else d."""
    if periodic:
        if d > 0.5 * length:
            return d - length
        if d < -0.5 * length:
            return d + length
    return d


@inline
def wrap_coordinate(s, length):
    """s (a coordinate relative to the box's lower face) mapped into [0, length)."""
    if s < 0.0 or s >= length:
        s -= length * math.floor(s / length)
        # floor-based reduction can land exactly on length for tiny negative s
        if s >= length:
            s -= length
        if s < 0.0:
            s = 0.0
    return s


@dataclass(frozen=True)
class Box:
    """Axis-aligned box [lo, hi) with a periodic flag per axis."""

    lo: tuple[float, ...]
    hi: tuple[float, ...]
    periodic: tuple[bool, ...]

    def __post_init__(self):
        d = len(self.lo)
        if d not in (2, 3) or len(self.hi) != d or len(self.periodic) != d:
            raise ValueError("Box needs lo, hi and periodic of equal length 2 or 3")
        if any(h <= l for l, h in zip(self.lo, self.hi)):
            raise ValueError(f"Box hi must exceed lo on every axis (lo={self.lo}, hi={self.hi})")

    @property
    def dim(self) -> int:
        return len(self.lo)

    @property
    def length(self) -> np.ndarray:
        """Edge lengths hi - lo per axis."""
        return np.array(self.hi, dtype=np.float64) - np.array(self.lo, dtype=np.float64)

    @property
    def volume(self) -> float:
        return float(np.prod(self.length))

    def arrays(self):
        """(lo, length, periodic-as-int) float/int arrays for kernels."""
        return (np.array(self.lo, dtype=np.float64), self.length.copy(),
                np.array(self.periodic, dtype=np.int64))

    def wrap(self, x: np.ndarray) -> None:
        """Map host positions (DIM, n) into [lo, hi) on periodic axes, in place (the backends
        wrap device positions with :func:`wrap_body`)."""
        lo, length, per = self.arrays()
        _wrap_host(x, lo, length, per)


@nb.njit(cache=True)
def _wrap_host(x, lo, length, per):
    for a in range(x.shape[0]):
        if per[a]:
            for i in range(x.shape[1]):
                x[a, i] = lo[a] + wrap_coordinate(x[a, i] - lo[a], length[a])


@lru_cache(maxsize=None)
def wrap_body(DIM):
    """Pointwise body: x_i wrapped into the box on its periodic axes, in place
    (inputs x, lo, length, per; output x)."""

    @body(f"DIM={DIM}", stage="domain.wrap")
    def wrap(i, P, O):
        for a in range(DIM):
            if P.per[a]:
                O.x[a, i] = P.lo[a] + wrap_coordinate(P.x[a, i] - P.lo[a], P.length[a])

    return wrap


WrapIn = namedtuple("WrapIn", "x lo length per", module=__name__)
WrapOut = namedtuple("WrapOut", "x")


def wrap(backend, box: Box, x) -> None:
    """Wrap device positions x (DIM, n) into the box, in place, on ``backend``."""
    lo, length, per = (backend.constant(a) for a in box.arrays())
    backend.launch(wrap_body(box.dim), x.shape[1], WrapIn(x, lo, length, per), WrapOut(x))
