"""Particle sets shared by the tests."""

import hashlib
from pathlib import Path

import numpy as np

from lesph.backends import make
from lesph.case import lattice as case_lattice
from lesph.domain import Box

# the CPU backend of the tests (keeps the process's thread count)
BE = make("cpu", None)


def lattice(n, L=1.0, dim=2):
    """The cell-centred lattice of n^dim particles in [0, L)^dim and its spacing."""
    dx = L / n
    return case_lattice((0.0,) * dim, (L,) * dim, dx), dx


def defaults(cls, **over):
    """A scheme's default parameters, with ``over`` replacing some."""
    return {k: v.default for k, v in cls.PARAMS.items()} | over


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


def random_state(dim, n, seed, box=None, amp=0.45, u_scale=1.0, nu=0.01):
    """A disordered periodic set with random velocities, densities and masses, its Setup and a
    neighbour table: (setup, nlist, x, u, rho, m)."""
    from lesph.neighbours import NeighbourList
    from lesph.schemes.base import Setup
    x, dx = disordered(n, dim=dim, amp=amp, seed=seed)
    rng = np.random.default_rng(seed + 100)
    N = x.shape[1]
    u = rng.normal(0, u_scale, (dim, N))
    rho = 1.0 + 0.01 * rng.uniform(-1, 1, N)
    m = rho * dx ** dim * rng.uniform(0.9, 1.1, N)
    setup = Setup(dim=dim, box=box or periodic_box(dim=dim), dx=dx, h=2 * dx, rho0=1.0,
                  c0=10.0, nu=nu, U=1.0)
    nl = NeighbourList(setup.box, 4 * dx, 0.5 * dx, BE)
    nl.build(x)
    return setup, nl, x, u, rho, m
