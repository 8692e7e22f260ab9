"""Wendland C2 smoothing kernel in 2D and 3D.

Sign convention (fixed here, once, for the whole code) [spec §0.3, §1]::

    x_ij = x_i - x_j,   r = |x_ij|,   q = r / h,
    grad_i W_ij = dW/dr * x_ij / r = F(r) * x_ij,   F(r) = (1/r) dW/dr <= 0,

so ``grad_i W_ij`` points from particle i towards particle j and
``grad_j W_ji = -grad_i W_ij``.

Wendland C2 [spec §1, C: pysph WendlandQuintic]::

    W(r, h) = alpha_d (1 - q/2)^4 (1 + 2q)   for 0 <= q <= 2, 0 otherwise,
    alpha_2 = 7 / (4 pi h^2),  alpha_3 = 21 / (16 pi h^3),
    F(r)    = -(5 alpha_d / h^2) (1 - q/2)^3.

The kernel radius is R = 2h; lesph uses h = 2 dx, so R = 4 dx.
Units: W in 1/length^DIM, F in 1/length^(DIM+2).
"""

from __future__ import annotations

import math

import numba as nb

SUPPORT_Q = 2.0  # kernel radius R = SUPPORT_Q * h


def alpha_d(dim: int, h: float) -> float:
    """Normalisation alpha_d of the Wendland C2 kernel (so that the integral of W is 1)."""
    if dim == 2:
        return 7.0 / (4.0 * math.pi * h * h)
    if dim == 3:
        return 21.0 / (16.0 * math.pi * h ** 3)
    raise ValueError(f"kernel dimension must be 2 or 3, got {dim}")


@nb.njit(inline="always", cache=True)
def wendland_c2_W(r, h, alpha):
    """W(r, h) = alpha (1 - q/2)^4 (1 + 2q) for q = r/h <= 2, else 0  [spec §1]."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    t2 = t * t
    return alpha * t2 * t2 * (1.0 + 2.0 * q)


@nb.njit(inline="always", cache=True)
def wendland_c2_F(r, h, alpha):
    """F(r) = W'(r)/r = -(5 alpha / h^2)(1 - q/2)^3, so grad_i W_ij = F x_ij  [spec §1].

    Finite (and equal to -5 alpha / h^2) at r = 0, where grad W itself is zero.
    """
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -5.0 * alpha / (h * h) * t * t * t
