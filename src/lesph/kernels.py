"""Wendland C2 smoothing kernel in 2D and 3D, and the resolution constants of lesph.

Sign convention (fixed here, once, for the whole code)  [docs/physics.md §1]::

    x_ij = x_i - x_j,   x_ji = x_j - x_i,   r = |x_ij|,   q = r / h,
    grad_i W_ij = dW/dr * x_ij / r = F(r) * x_ij,   F(r) = (1/r) dW/dr <= 0,

so ``grad_i W_ij`` points from particle i towards particle j and
``grad_j W_ji = -grad_i W_ij``.

Wendland C2 (Wendland 1995; Dehnen & Aly 2012)::

    W(r, h) = a_d (1 - q/2)^4 (1 + 2q)   for 0 <= q <= 2, 0 otherwise,
    a_2 = 7 / (4 pi h^2),  a_3 = 21 / (16 pi h^3)     (the normalisation, ``kernel_norm``),
    F(r)    = -(5 a_d / h^2) (1 - q/2)^3.

Resolution: h = H_OVER_DX dx = 2 dx and the kernel radius R = SUPPORT_Q h = 2h = 4 dx, the
convention of the delta-SPH family (every CNR-INM paper the seed builds on).  Every other module
takes h and R from :func:`smoothing_length` and :func:`kernel_radius`.
Units: W in 1/length^DIM, F in 1/length^(DIM+2).
"""

from __future__ import annotations

import math

from .physics._jit import physics

SUPPORT_Q = 2.0   # kernel radius R = SUPPORT_Q * h
H_OVER_DX = 2.0   # smoothing length h = H_OVER_DX * dx


def smoothing_length(dx: float) -> float:
    """h = 2 dx."""
    return H_OVER_DX * dx


def kernel_radius(h: float) -> float:
    """R = 2h (the support of the Wendland C2 kernel; = 4 dx)."""
    return SUPPORT_Q * h


def kernel_norm(dim: int, h: float) -> float:
    """Normalisation a_d of the Wendland C2 kernel (so that the integral of W is 1)."""
    if dim == 2:
        return 7.0 / (4.0 * math.pi * h * h)
    if dim == 3:
        return 21.0 / (16.0 * math.pi * h ** 3)
    raise ValueError(f"kernel dimension must be 2 or 3, got {dim}")


@physics
def wendland_c2_W(r, h, norm):
    """W(r, h) = a_d (1 - q/2)^4 (1 + 2q) for q = r/h <= 2, else 0   [docs/physics.md §1];
    ``norm`` = a_d of :func:`kernel_norm`."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    t2 = t * t
    return norm * t2 * t2 * (1.0 + 2.0 * q)


@physics
def wendland_c2_F(r, h, norm):
    """F(r) = W'(r)/r = -(5 a_d / h^2)(1 - q/2)^3, so grad_i W_ij = F x_ij   [docs/physics.md §1].

    Finite (and equal to -5 a_d / h^2) at r = 0, where grad W itself is zero.
    """
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -5.0 * norm / (h * h) * t * t * t


@physics
def x_ji_dot_gradW(F_ij, r2):
    """x_ji . grad_i W_ij = -F(r) r^2 (>= 0: grad_i W_ij is parallel to x_ji)   [docs/physics.md §1].

    The projection that every Laplacian-type pair term (pi_ij, psi_ij, the Lo-Shao viscosity)
    divides by r^2; x_ij . grad_i W_ij is its negative.  Units: 1/length^DIM.
    """
    return -F_ij * r2
