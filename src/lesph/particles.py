"""Particle state as a structure of arrays; vectors stored (DIM, n), float64, on a backend's
device (host NumPy arrays for the CPU backend).

Every particle has a *kind*: :data:`FLUID`, or :data:`WALL` for the fixed boundary particles of
a case with solid walls (:mod:`lesph.schemes.walls`).  A wall particle never moves; its ``u``
is the prescribed wall velocity (zero, or the lid speed of a moving wall) and its ``rho`` is
not integrated (the wall pass extrapolates its pressure and density from the fluid).  A wall
particle carries its wall's *normal projector* N (:mod:`lesph.geometry`): n n^T of the unit
normal n of the wall surface nearest it, or the sum over the faces of a box edge or corner it
lies behind; the wall pass mirrors the velocity components in N's range (docs/physics.md
§11.1).  N is zero on fluid particles.  A wall particle of a moving wall body carries the
body's number ``body`` (1, 2, ...; :mod:`lesph.motion`); 0 on fluid particles and on walls
that do not move (or slide in place with their constant u, a lid)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FLUID, WALL = 0, 1


@dataclass
class Particles:
    """Integrated fields x, u, rho; constant mass m and a permanent particle id."""

    x: np.ndarray      # (DIM, n) positions (m)
    u: np.ndarray      # (DIM, n) velocities (m/s)
    rho: np.ndarray    # (n,) densities (kg/m^3)
    m: np.ndarray      # (n,) masses (kg), constant
    id: np.ndarray     # (n,) int64 original index, follows the particle through reorderings
    kind: np.ndarray | None = None   # (n,) int64 FLUID or WALL (None: all fluid)
    N: np.ndarray | None = None      # (DIM*DIM, n) wall normal projectors, row-major (None: 0)
    body: np.ndarray | None = None   # (n,) int64 moving wall body, 1, 2, ...; 0 none (None: 0)

    def __post_init__(self):
        if self.kind is None:
            self.kind = np.full(self.id.shape, FLUID, dtype=np.int64) \
                if isinstance(self.id, np.ndarray) else None
        if self.kind is None:
            raise ValueError("kind must be given for device arrays")
        if self.N is None:
            if not isinstance(self.id, np.ndarray):
                raise ValueError("N must be given for device arrays")
            self.N = np.zeros((self.x.shape[0] ** 2, self.id.shape[0]))
        if self.body is None:
            if not isinstance(self.id, np.ndarray):
                raise ValueError("body must be given for device arrays")
            self.body = np.zeros(self.id.shape, dtype=np.int64)
        for f in ("x", "u", "rho", "m", "N"):
            if getattr(self, f).dtype != np.float64:
                raise ValueError(f"{f} must be float64, got {getattr(self, f).dtype}")
        for f in ("id", "kind", "body"):
            if getattr(self, f).dtype != np.int64:
                raise ValueError(f"{f} must be int64, got {getattr(self, f).dtype}")
        d, n = self.x.shape
        if d not in (2, 3):
            raise ValueError(f"positions must be (DIM, n) with DIM 2 or 3, got {self.x.shape}")
        for name in ("u",):
            if getattr(self, name).shape != (d, n):
                raise ValueError(f"{name} must have shape {(d, n)}")
        if self.N.shape != (d * d, n):
            raise ValueError(f"N must have shape {(d * d, n)}")
        for name in ("rho", "m", "id", "kind", "body"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"{name} must have shape {(n,)}")

    @property
    def dim(self) -> int:
        return self.x.shape[0]

    @property
    def n(self) -> int:
        return self.x.shape[1]

    FIELDS = ("x", "u", "rho", "m", "id", "kind", "N", "body")
    # the fields a snapshot may show, by snapshot name (x is its points)
    SNAPSHOT = {"velocity": "u", "rho": "rho", "m": "m", "id": "id", "kind": "kind"}

    @staticmethod
    def stored(walls: bool) -> tuple[str, ...]:
        """The fields a checkpoint keeps: N and body only in a case with walls (zero
        without)."""
        return Particles.FIELDS if walls else Particles.FIELDS[:-2]

    @classmethod
    def from_arrays(cls, arrays: dict) -> "Particles":
        """Particles of host arrays by field name; N and body zero where absent."""
        return cls(*(arrays.get(f) for f in cls.FIELDS))

    def to(self, backend) -> "Particles":
        """The same particles with every array moved to ``backend``'s device."""
        return Particles(*(backend.to_device(getattr(self, f)) for f in self.FIELDS))

    def permute(self, order, backend) -> None:
        """Reorder every particle array on ``backend``: new particle k is old particle order[k]."""
        for f in self.FIELDS:
            setattr(self, f, backend.permute(getattr(self, f), order))
