"""Particle sets shared by the tests."""

import hashlib
from pathlib import Path

import numpy as np

from lesph.backends import make
from lesph.domain import Box

# the CPU backend of the tests (keeps the process's thread count)
BE = make("cpu", None)


def lattice(n, L=1.0, dim=2):
    dx = L / n
    g = (np.arange(n) + 0.5) * dx
    grids = np.meshgrid(*([g] * dim), indexing="ij")
    return np.vstack([a.ravel() for a in grids]), dx


def periodic_box(L=1.0, dim=2):
    return Box((0.0,) * dim, (L,) * dim, (True,) * dim)


def disordered(n, L=1.0, dim=2, amp=0.3, seed=0):
    """Lattice with uniform random displacements of +-amp dx, wrapped into the periodic box."""
    x, dx = lattice(n, L, dim)
    rng = np.random.default_rng(seed)
    x = x + amp * dx * rng.uniform(-1, 1, x.shape)
    periodic_box(L, dim).wrap(x)
    return x, dx


def temp_files(directory: Path) -> list[str]:
    """Names of the atomic writers' temporary files in a directory."""
    return sorted(p.name for p in directory.iterdir() if ".tmp-" in p.name)


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()
