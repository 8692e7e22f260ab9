"""Rectangular box with any subset of axes periodic; minimum-image displacement.

Periodicity lives in the displacement function (as in JAX-MD): pair terms never see ghosts,
they see the minimum-image displacement (``lesph.vec`` ``disp``, and the neighbour build).  Positions on a periodic axis are kept in
[lo, lo + L) by :meth:`Box.wrap`, which maps a particle exactly on the upper face to the lower
face exactly once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np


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
        return np.array(self.hi, dtype=np.float64) - np.array(self.lo, dtype=np.float64)

    @property
    def volume(self) -> float:
        return float(np.prod(self.length))

    def arrays(self):
        """(lo, length, periodic-as-int) float/int arrays for kernels."""
        return (np.array(self.lo, dtype=np.float64), self.length.copy(),
                np.array(self.periodic, dtype=np.int64))

    def wrap(self, x: np.ndarray) -> None:
        """Map positions (DIM, n) into [lo, hi) on periodic axes, in place."""
        lo, length, per = self.arrays()
        wrap_positions(x, lo, length, per)

    def outside(self, x: np.ndarray) -> np.ndarray:
        """Indices of particles outside the box on a non-periodic axis (lost particles)."""
        bad = np.zeros(x.shape[1], dtype=bool)
        for a in range(self.dim):
            if not self.periodic[a]:
                bad |= (x[a] < self.lo[a]) | (x[a] >= self.hi[a])
        return np.flatnonzero(bad)

    def to_dict(self) -> dict:
        return {"lo": list(self.lo), "hi": list(self.hi), "periodic": list(self.periodic)}


@nb.njit(cache=True)
def wrap_positions(x, lo, length, per):
    """In-place periodic wrap into [lo, lo + L); exact for points on the faces."""
    dim, n = x.shape
    for a in range(dim):
        if per[a] == 0:
            continue
        L = length[a]
        l0 = lo[a]
        for i in range(n):
            s = x[a, i] - l0
            if s < 0.0 or s >= L:
                s -= L * np.floor(s / L)
                # floor-based reduction can land exactly on L for tiny negative s
                if s >= L:
                    s -= L
                if s < 0.0:
                    s = 0.0
            x[a, i] = l0 + s
