"""The viscous operators summed over a lattice (review of 2026-12-24, §3; docs/physics.md §2.7):
the pair functions of lesph applied to quadratic velocity fields at a particle of an infinite
square (cubic) lattice, V = dx^d, rho = rho0, against the exact operator.

* shear u = (y^2, 0, 0): Laplacian u = (2, 0, 0), grad div u = 0;
* normal u = (x^2, 0, 0): Laplacian u = (2, 0, 0), grad div u = (2, 0, 0).

Monaghan-Gingold approximates Laplacian u + 2 grad div u (exact: 2 and 6), Morris Laplacian u
(exact: 2 and 2).  The sums are exact for quadratics up to the lattice's moments, so the
ratios are the operators' bias on ordered particles, independent of resolution.
"""

import itertools

import numpy as np
import pytest

from lesph.kernels import (SUPPORT_Q, kernel_norm, wendland_c2_F, x_ji_dot_gradW)
from lesph.physics.momentum import (monaghan_gingold_K, pi_ij, viscous_acceleration_ij,
                                    viscous_acceleration_morris_ij)

FIELDS = {"shear": (lambda x: x[1] ** 2, 2.0, 2.0), "normal": (lambda x: x[0] ** 2, 6.0, 2.0)}


def lattice_sums(dim, h_dx, field):
    """(MG, Morris) x-acceleration at the origin, each over its exact value (nu = 1)."""
    dx = 1.0
    h = h_dx * dx
    norm = kernel_norm(dim, h)
    K = monaghan_gingold_K(dim)
    f, exact_mg, exact_morris = FIELDS[field]
    n = int(SUPPORT_Q * h_dx) + 1
    mg = morris = 0.0
    for k in itertools.product(range(-n, n + 1), repeat=dim):
        x = np.array(k, dtype=float) * dx               # x_ji (particle i at the origin)
        r2 = float(x @ x)
        r = np.sqrt(r2)
        if r2 == 0.0 or r >= SUPPORT_Q * h:
            continue
        F = wendland_c2_F(r, h, norm)
        grad_x = -F * x[0]                              # grad_i W_ij = -F x_ji
        u_ji = f(x)                                     # u_x(x_j) - u_x(0); u_y = u_z = 0
        mg += viscous_acceleration_ij(1.0, pi_ij(u_ji * x[0], r2), 1.0, 1.0, K, dx ** dim) \
            * grad_x
        morris += viscous_acceleration_morris_ij(1.0, 1.0, 1.0, x_ji_dot_gradW(F, r2), r2,
                                                 dx ** dim) * u_ji
    return mg / exact_mg, morris / exact_morris


@pytest.mark.parametrize("dim", [2, 3])
def test_morris_is_consistent_on_the_lattice_and_mg_is_not(dim):
    """Morris within 0.3 % of the Laplacian for shear and normal strain at h/dx = 1.5, 2, 2.5;
    Monaghan-Gingold's shear sum falls short by more than 1.5 % at the default h = 2 dx (the
    fourth-rank lattice moment its projection brings in), and the two disagree on the normal
    and shear components (anisotropy).  ``pytest -s`` prints the table."""
    rows = {}
    for h_dx in (1.5, 2.0, 2.5):
        rows[h_dx] = {fd: lattice_sums(dim, h_dx, fd) for fd in FIELDS}
        print(f"\n{dim}D h/dx {h_dx}: " + ", ".join(
            f"{fd} MG {mg:.4f} Morris {mo:.4f}" for fd, (mg, mo) in rows[h_dx].items()))
        for fd, (mg, mo) in rows[h_dx].items():
            assert abs(mo - 1.0) < 3e-3, (dim, h_dx, fd, mo)
    mg_shear, mg_normal = rows[2.0]["shear"][0], rows[2.0]["normal"][0]
    assert mg_shear < 0.985 and mg_normal > 1.005, (mg_shear, mg_normal)
