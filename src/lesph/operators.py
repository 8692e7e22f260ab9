"""Generic SPH operators as per-particle gather bodies (kernel sum, B_i, renormalised gradient).

Used by the schemes' first pass and directly by tests and diagnostics.  The bodies are made by
factories that capture DIM as a compile-time constant.
"""

from __future__ import annotations

from collections import namedtuple
from functools import lru_cache

import numpy as np

from . import kernels
from .backends import cpu
from .physics.operators import gradient_weight_ij, renormalisation_weight_ij
from .vec import vector_ops

# Inputs every neighbour gather needs: positions, neighbour table, box and kernel constants.
# Body input tuples are flat (GEOMETRY_FIELDS + their own fields): Numba's parfor lowering
# rejects nested tuples of arrays.
GEOMETRY_FIELDS = ("x", "nbr", "nnbr", "L", "per", "h", "alpha", "R2")


def inputs(name, fields, module):
    """namedtuple type for a body's inputs: the geometry fields followed by ``fields``.

    ``module`` must be the defining module's ``__name__`` and ``name`` its attribute name there:
    the type is pickled by reference into Numba's cache index.
    """
    return namedtuple(name, GEOMETRY_FIELDS + tuple(fields.split()), module=module)



# determinant below which B_i is treated as singular (isolated particle): L_i = I
DET_TINY = 1e-12


def geometry(x, nlist, h):
    """Values of GEOMETRY_FIELDS for positions x on the table ``nlist`` with smoothing length h.

    Bodies turn the box arrays ``L`` and ``per`` into tuples before their pair loop (lesph.vec
    explains why); Numba's parfor lowering does not accept tuples nested in the inputs."""
    R = kernels.SUPPORT_Q * h
    return (x, nlist.nbr, nlist.count, nlist.length, nlist.per, float(h),
            float(kernels.alpha_d(x.shape[0], h)), float(R * R))


@lru_cache(maxsize=None)
def moments_body(DIM):
    """Gamma_i = sum_j W_ij V_j (self term included) and B_i = sum_j x_ji (x) grad_i W_ij V_j."""
    v = vector_ops(DIM)
    load, tup, disp, dot, scale, mzero, outer_axpy, mstore = (
        v.load, v.tup, v.disp, v.dot, v.scale, v.mzero, v.outer_axpy, v.mstore)
    W = kernels.wendland_c2_W
    F = kernels.wendland_c2_F

    @cpu.body(f"DIM={DIM}")
    def body(i, P, O):
        x, nbr, L, per, V = P.x, P.nbr, tup(P.L), tup(P.per), P.V
        h, alpha, R2 = P.h, P.alpha, P.R2
        xi = load(x, i)
        gam = W(0.0, h, alpha) * V[i]
        B = mzero()
        for k in range(P.nnbr[i]):
            j = nbr[i, k]
            x_ji = disp(xi, load(x, j), L, per)
            r2 = dot(x_ji, x_ji)
            if r2 >= R2:
                continue
            r = np.sqrt(r2)
            gam += W(r, h, alpha) * V[j]
            gradW = scale(-F(r, h, alpha), x_ji)
            B = outer_axpy(renormalisation_weight_ij(V[j]), x_ji, gradW, B)
        O.gamma[i] = gam
        mstore(O.B, i, B)

    return body


@lru_cache(maxsize=None)
def gradient_body(DIM):
    """Renormalised gradient <grad f>^L_i = L_i sum_j (f_j - f_i) grad_i W_ij V_j  [Headway eq. 20]."""
    v = vector_ops(DIM)
    load, tup, store, zero, disp, dot, scale, axpy, mzero, outer_axpy, matvec, inverse = (
        v.load, v.tup, v.store, v.zero, v.disp, v.dot, v.scale, v.axpy, v.mzero, v.outer_axpy,
        v.matvec, v.inverse)
    F = kernels.wendland_c2_F

    @cpu.body(f"DIM={DIM}")
    def body(i, P, O):
        x, nbr, L, per, V, f = P.x, P.nbr, tup(P.L), tup(P.per), P.V, P.f
        h, alpha, R2 = P.h, P.alpha, P.R2
        xi = load(x, i)
        fi = f[i]
        B = mzero()
        grad = zero()
        for k in range(P.nnbr[i]):
            j = nbr[i, k]
            x_ji = disp(xi, load(x, j), L, per)
            r2 = dot(x_ji, x_ji)
            if r2 >= R2:
                continue
            gradW = scale(-F(np.sqrt(r2), h, alpha), x_ji)
            B = outer_axpy(renormalisation_weight_ij(V[j]), x_ji, gradW, B)
            grad = axpy(gradient_weight_ij(fi, f[j], V[j]), gradW, grad)
        store(O.grad, i, matvec(inverse(B, DET_TINY), grad))

    return body


MomentsIn = inputs("MomentsIn", "V", __name__)
MomentsOut = namedtuple("MomentsOut", "gamma B")
GradientIn = inputs("GradientIn", "V f", __name__)
GradientOut = namedtuple("GradientOut", "grad")


def kernel_moments(x, V, nlist, h):
    """(Gamma (n,), B (DIM*DIM, n)) on the current neighbour table."""
    dim, n = x.shape
    out = MomentsOut(np.empty(n), np.empty((dim * dim, n)))
    cpu.launch(moments_body(dim), n, MomentsIn(*geometry(x, nlist, h), V), out)
    return out


def renormalised_gradient(x, V, f, nlist, h):
    """<grad f>^L (DIM, n) of a scalar field f on the current neighbour table."""
    dim, n = x.shape
    out = GradientOut(np.empty((dim, n)))
    cpu.launch(gradient_body(dim), n, GradientIn(*geometry(x, nlist, h), V, f), out)
    return out.grad
