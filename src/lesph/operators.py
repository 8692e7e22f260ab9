"""SPH operators, written once: kernel sums, the correction matrix B_i and its inverse L_i,
difference and renormalised gradients   [docs/physics.md §2.2, §2.3].

    Gamma_i        = sum_j W_ij V_j   (self term included)                       kernel sum
    B_i            = sum_j x_ji (x) grad_i W_ij V_j,   L_i = B_i^-1              [Headway eq. 20]
    <grad f>_i     = sum_j (f_j - f_i) grad_i W_ij V_j                           difference gradient
    <grad f>^L_i   = L_i <grad f>_i                   exact for linear f          [Headway eq. 20]
    G_i            = sum_j (u_j - u_i) (x) grad_i W_ij V_j,   G^L_i = G_i L_i^T   velocity gradient

(on a Cartesian lattice with h = 2 dx, Gamma = 1.0012 and B = 0.9992 I).  Two passes use them:

* the **gradient pass** (:func:`gradient_pass`): B_i, G_i, <grad rho>_i and the shifting sum in
  one neighbour loop, closed by a per-particle ``finish`` that each scheme supplies (the LES
  closures, the SPS stress, the delta-SPH density gradient, the vorticity of the diagnostics);
* the **kernel-sum pass** (:func:`kernel_sum_pass`): Gamma_i, grad Gamma_i and the summation
  density sum_j m_j W_ij (packing, Shepard filter).

The host-level functions at the end (:func:`kernel_sum`, :func:`correction_matrix`,
:func:`renormalised_density_gradient`) run them on the current neighbour table.
"""

from __future__ import annotations

from functools import lru_cache

from .gather import MATRIX, SCALAR, VECTOR, inline, inputs, outputs, pair_gather
from .kernels import kernel_norm, kernel_radius, wendland_c2_W
from .physics.shifting import shifting_weight_ij
from .vec import namespace, vector_ops

# |det B_i| at or below which B_i is treated as singular (an isolated particle): L_i = I
DET_TINY = 1e-12
# the smallest eigenvalue of B_i at or below which it is ill-conditioned and L_i = I: 0.2, the
# bound under which Marrone et al. 2010 (J. Comput. Phys. 229, §2.2) find only free-surface
# particles with a strongly truncated support (B_i ~ I inside the fluid; ~0.5 on a flat free
# surface, where L_i still restores linear fields)   [docs/physics.md §11.4]
LAMBDA_ILL = 0.2


def geometry(x, nlist, h) -> tuple:
    """Values of :data:`lesph.gather.GEOMETRY_FIELDS` for positions x on the table ``nlist``
    with smoothing length h."""
    R = kernel_radius(h)
    be = nlist.backend
    return (x, nlist.nbr, nlist.count, be.constant(nlist.length), be.constant(nlist.per),
            float(h), float(kernel_norm(x.shape[0], h)), float(R * R))


@lru_cache(maxsize=None)
def sph_operators(DIM: int):
    """The operator building blocks for dimension DIM, as inline functions of tuples."""
    v = vector_ops(DIM)

    @inline
    def grad_W(F, x_ji):
        """grad_i W_ij = F x_ij = -F x_ji (points from i towards j)."""
        return v.scale(-F, x_ji)

    @inline
    def correction_matrix_add(B, x_ji, gradW, V_j):
        """B_i + x_ji (x) grad_i W_ij V_j   [Headway eq. 20]."""
        return v.outer_axpy(V_j, x_ji, gradW, B)

    @inline
    def difference_gradient_add(g, f_i, f_j, gradW, V_j):
        """g + (f_j - f_i) grad_i W_ij V_j of a scalar field f."""
        return v.axpy((f_j - f_i) * V_j, gradW, g)

    @inline
    def vector_difference_gradient_add(G, u_ji, gradW, V_j):
        """G + (u_j - u_i) (x) grad_i W_ij V_j of a vector field u (G[a*d + b] ~ du_a/dx_b)."""
        return v.outer_axpy(V_j, u_ji, gradW, G)

    @inline
    def correction_inverse(B):
        """L_i = B_i^-1; the identity where B_i is singular or ill-conditioned (smallest
        eigenvalue of its symmetric part <= LAMBDA_ILL)   [Headway eq. 20; docs/physics.md
        §11.4]."""
        if not v.sym_eigenvalues_above(B, LAMBDA_ILL):
            return v.identity()
        return v.inverse(B, DET_TINY)

    @inline
    def renormalised(L, g):
        """<grad f>^L_i = L_i <grad f>_i   [Headway eq. 20]."""
        return v.matvec(L, g)

    @inline
    def renormalised_vector(G, L):
        """G^L_i = G_i L_i^T: G^L[a, b] = sum_j (u_j - u_i)_a (L_i grad_i W_ij)_b V_j."""
        return v.mmul_t(G, L)

    return namespace(f"lesph.operators.ops{DIM}",
                     {k: f for k, f in locals().items() if k not in ("v", "DIM")})


def gradient_pass(DIM, finish, stage: str, spec: str, CORRECTED=True, DENSITY=False,
                  VELOCITY=False, SHIFTING=False, N_PST=4):
    """The gradient pass: a pair gather accumulating, for particle i,

        acc = (B_i [if CORRECTED], G_i [if VELOCITY], <grad rho>_i [if DENSITY], S_i [if SHIFTING]),
        S_i = sum_j [1 + R_pst (W_ij/W(dx))^n_pst] grad_i W_ij V_j   (shifting sum, Headway eq. 24),

    then ``finish(i, c, acc, P, O)`` with c = (u_i, rho_i) (unused terms are zero tuples).
    Inputs: the geometry, ``V`` and, as the flags need them, ``u``, ``rho``, ``W_dx``, ``R_pst``.
    N_PST: the exponent n_pst, a compile-time constant (a few multiplications, not a pow()).
    """
    v = vector_ops(DIM)
    op = sph_operators(DIM)
    load, zero, mzero, axpy = v.load, v.zero, v.mzero, v.axpy
    W = wendland_c2_W

    @inline
    def init(i, P):
        u_i = load(P.u, i) if VELOCITY else zero()
        rho_i = P.rho[i] if DENSITY else 0.0
        return (u_i, rho_i), (mzero(), mzero(), zero(), zero())

    @inline
    def pair(c, acc, j, x_ji, r2, r, F, P):
        u_i, rho_i = c
        B, G, grho, S = acc
        gradW = op.grad_W(F, x_ji)
        V_j = P.V[j]
        if CORRECTED:
            B = op.correction_matrix_add(B, x_ji, gradW, V_j)
        if VELOCITY:
            G = op.vector_difference_gradient_add(G, axpy(-1.0, u_i, load(P.u, j)), gradW, V_j)
        if DENSITY:
            grho = op.difference_gradient_add(grho, rho_i, P.rho[j], gradW, V_j)
        if SHIFTING:
            w = shifting_weight_ij(W(r, P.h, P.kernel_norm), P.W_dx, P.R_pst, N_PST)
            S = axpy(w * V_j, gradW, S)
        return (B, G, grho, S)

    flags = f"corrected={CORRECTED},density={DENSITY},velocity={VELOCITY},shifting={SHIFTING}"
    return pair_gather(v, init, pair, finish, stage,
                       f"DIM={DIM},{flags},n_pst={N_PST}|{spec}")


def kernel_sum_pass(DIM, finish, stage: str, spec: str, GRADIENT=False, MASS=False):
    """The kernel-sum pass: a pair gather accumulating, for particle i (self term included),

        acc = (Gamma_i = sum_j W_ij V_j,  grad Gamma_i = sum_j grad_i W_ij V_j [if GRADIENT],
               sum_j m_j W_ij [if MASS]),

    then ``finish(i, acc, P, O)``.  Inputs: the geometry, ``V`` and (MASS) ``m``.
    """
    v = vector_ops(DIM)
    op = sph_operators(DIM)
    zero, axpy = v.zero, v.axpy
    W = wendland_c2_W

    @inline
    def init(i, P):
        W0 = W(0.0, P.h, P.kernel_norm)
        return 0, (W0 * P.V[i], zero(), W0 * P.m[i] if MASS else 0.0)

    @inline
    def pair(c, acc, j, x_ji, r2, r, F, P):
        gam, grad, mW = acc
        w = W(r, P.h, P.kernel_norm)
        gam += w * P.V[j]
        if GRADIENT:
            grad = axpy(P.V[j], op.grad_W(F, x_ji), grad)
        if MASS:
            mW += w * P.m[j]
        return (gam, grad, mW)

    @inline
    def finish_i(i, c, acc, P, O):
        finish(i, acc, P, O)

    return pair_gather(v, init, pair, finish_i, stage,
                       f"DIM={DIM},gradient={GRADIENT},mass={MASS}|{spec}")


# ------------------------------------------------------------------ host-level operators
KernelSumIn = inputs("KernelSumIn", "V", __name__)
KernelSumOut = outputs("KernelSumOut", __name__, gamma=SCALAR)
CorrectionIn = inputs("CorrectionIn", "V", __name__)
CorrectionOut = outputs("CorrectionOut", __name__, B=MATRIX)
DensityGradientIn = inputs("DensityGradientIn", "V rho", __name__)
DensityGradientOut = outputs("DensityGradientOut", __name__, gL=VECTOR)


@lru_cache(maxsize=None)
def _kernel_sum_body(DIM):
    @inline
    def finish(i, acc, P, O):
        O.gamma[i] = acc[0]
    return kernel_sum_pass(DIM, finish, "operators.kernel_sum", "gamma")


@lru_cache(maxsize=None)
def _correction_body(DIM):
    v = vector_ops(DIM)

    @inline
    def finish(i, c, acc, P, O):
        v.mstore(O.B, i, acc[0])
    return gradient_pass(DIM, finish, "operators.correction_matrix", "B")


@lru_cache(maxsize=None)
def density_gradient_body(DIM):
    """gL_i = <grad rho>^L_i = L_i sum_j (rho_j - rho_i) grad_i W_ij V_j   [Headway eq. 20]
    (inputs geometry, V, rho; output gL)."""
    v = vector_ops(DIM)
    op = sph_operators(DIM)

    @inline
    def finish(i, c, acc, P, O):
        B, G, grho, S = acc
        v.store(O.gL, i, op.renormalised(op.correction_inverse(B), grho))
    return gradient_pass(DIM, finish, "operators.density_gradient", "gL", DENSITY=True)


def kernel_sum(backend, x, V, nlist, h):
    """Gamma_i = sum_j W_ij V_j (n,) on the current neighbour table."""
    out = KernelSumOut(backend.empty(x.shape[1]))
    backend.launch(_kernel_sum_body(x.shape[0]), x.shape[1],
                   KernelSumIn(*geometry(x, nlist, h), V), out)
    return out.gamma


def correction_matrix(backend, x, V, nlist, h):
    """B_i (DIM*DIM, n), row-major, on the current neighbour table."""
    dim, n = x.shape
    out = CorrectionOut(backend.empty((dim * dim, n)))
    backend.launch(_correction_body(dim), n, CorrectionIn(*geometry(x, nlist, h), V), out)
    return out.B


def renormalised_density_gradient(backend, x, V, rho, nlist, h):
    """<grad rho>^L (DIM, n) on the current neighbour table."""
    dim, n = x.shape
    out = DensityGradientOut(backend.empty((dim, n)))
    backend.launch(density_gradient_body(dim), n, DensityGradientIn(*geometry(x, nlist, h), V, rho),
                   out)
    return out.gL

