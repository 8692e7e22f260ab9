"""Halo share and neighbour count of the MPI decomposition at rank counts this machine cannot
run: the blocks, halo zones and neighbour ranks are those of lesph.parallel.decomposition
itself (built with a stand-in communicator of the given size), counted in cells; for the
uniform flows here the particles per cell are uniform, so cells count particles.

    python benchmarks/halo_share.py     # markdown table on stdout (docs/parallel.md)
"""

from __future__ import annotations

import numpy as np

from lesph.backends import make
from lesph.domain import Box
from lesph.kernels import kernel_radius
from lesph.neighbours import NeighbourList
from lesph.parallel.decomposition import Decomposition

SKIN = 0.5          # numerics.neighbour_skin (dx)


class Grid:
    """Rank ``rank`` of ``size`` ranks in MPI_Dims_create's grid (mpi4py's, when installed)."""

    parallel = True

    def __init__(self, rank, size, dim):
        self.rank, self.size, self.dim = rank, size, dim

    def dims(self, ndim):
        from mpi4py import MPI
        return list(MPI.Compute_dims(self.size, [0] * ndim))


def shares(L_dx: int, dim: int, size: int) -> dict:
    be = make("cpu", None)
    box = Box((0.0,) * dim, (float(L_dx),) * dim, (True,) * dim)
    nl = NeighbourList(box, kernel_radius(2.0), SKIN, be)       # h = 2 dx, lengths in dx
    d0 = Decomposition(Grid(0, size, dim), be, box, nl)
    share, neigh, owned_cells = [], [], []
    for r in range(size):
        d = d0 if r == 0 else Decomposition(Grid(r, size, dim), be, box, nl)
        own = np.prod([d.starts[a][d.coords[a] + 1] - d.starts[a][d.coords[a]]
                       for a in range(dim)])
        zone = np.prod([d.zone[a][d.coords[a]].sum() for a in range(dim)])
        share.append((zone - own) / own)
        neigh.append(len(d.neighbours))
        owned_cells.append(own)
    cell = L_dx / float(nl.nc[0])
    return {"grid": "x".join(map(str, d0.P)), "cells": int(nl.nc[0]), "cell_dx": cell,
            "particles_per_rank": L_dx ** dim / size,
            "block_dx": [L_dx / p for p in d0.P],
            "halo_share_mean": float(np.mean(share)), "halo_share_max": float(np.max(share)),
            "imbalance": float(np.max(owned_cells) / np.mean(owned_cells)),
            "neighbours_max": int(max(neigh))}


def main() -> None:
    print("| case | ranks | grid | particles per rank | block (dx) | halo / owned, mean | "
          "max | largest block / mean | neighbour ranks |")
    print("|---|---|---|---|---|---|---|---|---|")
    for label, L_dx, dim, ranks in (("2D, L/dx = 1200", 1200, 2, (2, 4, 16, 64, 256, 1024)),
                                    ("3D, 256^3", 256, 3, (2, 8, 64, 256, 1024))):
        for P in ranks:
            s = shares(L_dx, dim, P)
            block = " x ".join(f"{b:.0f}" for b in s["block_dx"])
            print(f"| {label} | {P} | {s['grid']} | {s['particles_per_rank']:,.0f} | {block} | "
                  f"{100 * s['halo_share_mean']:.1f} % | {100 * s['halo_share_max']:.1f} % | "
                  f"{s['imbalance']:.3f} | {s['neighbours_max']} |")


if __name__ == "__main__":
    main()
