"""Particle state as a structure of arrays; vectors stored (DIM, n), float64."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Particles:
    """Integrated fields x, u, rho; constant mass m and a permanent particle id."""

    x: np.ndarray      # (DIM, n) positions (m)
    u: np.ndarray      # (DIM, n) velocities (m/s)
    rho: np.ndarray    # (n,) densities (kg/m^3)
    m: np.ndarray      # (n,) masses (kg), constant
    id: np.ndarray     # (n,) int64 original index, follows the particle through reorderings

    def __post_init__(self):
        self.x = np.ascontiguousarray(self.x, dtype=np.float64)
        self.u = np.ascontiguousarray(self.u, dtype=np.float64)
        self.rho = np.ascontiguousarray(self.rho, dtype=np.float64)
        self.m = np.ascontiguousarray(self.m, dtype=np.float64)
        self.id = np.ascontiguousarray(self.id, dtype=np.int64)
        d, n = self.x.shape
        if d not in (2, 3):
            raise ValueError(f"positions must be (DIM, n) with DIM 2 or 3, got {self.x.shape}")
        for name in ("u",):
            if getattr(self, name).shape != (d, n):
                raise ValueError(f"{name} must have shape {(d, n)}")
        for name in ("rho", "m", "id"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"{name} must have shape {(n,)}")

    @property
    def dim(self) -> int:
        return self.x.shape[0]

    @property
    def n(self) -> int:
        return self.x.shape[1]

    FIELDS = ("x", "u", "rho", "m", "id")

    def permute(self, order: np.ndarray) -> None:
        """Reorder every particle array: new particle k is old particle order[k]."""
        for f in self.FIELDS:
            a = getattr(self, f)
            setattr(self, f, np.ascontiguousarray(a[..., order]))

    def copy(self) -> "Particles":
        return Particles(*(getattr(self, f).copy() for f in self.FIELDS))
