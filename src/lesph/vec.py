"""Small-vector algebra on tuples, specialised for a compile-time dimension.

Bodies are written once, dimension-generic, in terms of these helpers; the factory
:func:`vector_ops` returns inline njit functions for DIM = 2 or 3, so that a 2D run carries no
dead z row.  Vectors are UniTuples of length DIM, matrices row-major UniTuples of length
DIM*DIM (``M[a*DIM + b]``).  Everything is inlined at Numba IR level, so the same helpers serve
CPU launchers and CUDA kernels.

Performance rule: helpers called inside a pair loop take tuples and scalars, never arrays other
than the one they load from.  Passing the box arrays into an inlined helper made every pair pay
for reference counting, which cost 40 % on one thread and most of the 2-thread speed-up.
"""

from __future__ import annotations

import math

import types
from functools import lru_cache

from .domain import minimum_image
from .gather import inline as _jit


@lru_cache(maxsize=None)
def vector_ops(DIM: int) -> types.ModuleType:
    if DIM == 2:
        @_jit
        def load(a, i):
            return (a[0, i], a[1, i])

        @_jit
        def store(a, i, v):
            a[0, i] = v[0]
            a[1, i] = v[1]

        @_jit
        def tup(a):
            """(a[0], a[1]) of a 1-D array: box data as scalars for the pair loop."""
            return (a[0], a[1])

        @_jit
        def zero():
            return (0.0, 0.0)

        @_jit
        def disp(xi, xj, length, per):
            """Minimum-image x_j - x_i (= x_ji); length and per are tuples (box edges, periodic)."""
            return (minimum_image(xj[0] - xi[0], length[0], per[0]),
                    minimum_image(xj[1] - xi[1], length[1], per[1]))

        @_jit
        def dot(a, b):
            return a[0] * b[0] + a[1] * b[1]

        @_jit
        def axpy(s, a, b):
            """b + s a"""
            return (b[0] + s * a[0], b[1] + s * a[1])

        @_jit
        def scale(s, a):
            return (s * a[0], s * a[1])

        @_jit
        def mzero():
            return (0.0, 0.0, 0.0, 0.0)

        @_jit
        def identity():
            return (1.0, 0.0, 0.0, 1.0)

        @_jit
        def outer_axpy(s, a, b, M):
            """M + s a⊗b  (row-major)."""
            return (M[0] + s * a[0] * b[0], M[1] + s * a[0] * b[1],
                    M[2] + s * a[1] * b[0], M[3] + s * a[1] * b[1])

        @_jit
        def matvec(M, v):
            return (M[0] * v[0] + M[1] * v[1], M[2] * v[0] + M[3] * v[1])

        @_jit
        def mmul_t(A, B):
            """A B^T (row-major 2x2)."""
            return (A[0] * B[0] + A[1] * B[1], A[0] * B[2] + A[1] * B[3],
                    A[2] * B[0] + A[3] * B[1], A[2] * B[2] + A[3] * B[3])

        @_jit
        def sym(M):
            """(M + M^T) / 2."""
            o = 0.5 * (M[1] + M[2])
            return (M[0], o, o, M[3])

        @_jit
        def trace(M):
            return M[0] + M[3]

        @_jit
        def curl(G):
            """Curl of the field whose gradient is G (G[a*2 + b] = d u_a / d x_b): the scalar
            d u_y/dx - d u_x/dy."""
            return G[2] - G[1]

        @_jit
        def mload(a, i):
            return (a[0, i], a[1, i], a[2, i], a[3, i])

        @_jit
        def mstore(a, i, M):
            a[0, i] = M[0]
            a[1, i] = M[1]
            a[2, i] = M[2]
            a[3, i] = M[3]

        @_jit
        def det(M):
            return M[0] * M[3] - M[1] * M[2]

        @_jit
        def sym_eigenvalues_above(M, t):
            """Whether every eigenvalue of the symmetric part (M + M^T)/2 exceeds t: the leading
            principal minors of (M + M^T)/2 - t I are all positive (Sylvester's criterion)."""
            a, d, b = M[0] - t, M[3] - t, 0.5 * (M[1] + M[2])
            return a > 0.0 and a * d - b * b > 0.0

        @_jit
        def sym_min_eigenvalue(M):
            """The smallest eigenvalue of the symmetric part (M + M^T)/2."""
            a, d, b = M[0], M[3], 0.5 * (M[1] + M[2])
            return 0.5 * (a + d) - math.sqrt(0.25 * (a - d) * (a - d) + b * b)

        @_jit
        def spin(w, b, r):
            """Omega x r with Omega = w[0, b] along z (column b of a (1, n) table):
            Omega (-r_y, r_x)."""
            W = w[0, b]
            return (-W * r[1], W * r[0])

        @_jit
        def inverse(M, tiny):
            """Inverse of a 2x2 matrix; the identity when |det| <= tiny (degenerate support)."""
            d = det(M)
            if abs(d) <= tiny:
                return (1.0, 0.0, 0.0, 1.0)
            r = 1.0 / d
            return (M[3] * r, -M[1] * r, -M[2] * r, M[0] * r)

    elif DIM == 3:
        @_jit
        def load(a, i):
            return (a[0, i], a[1, i], a[2, i])

        @_jit
        def spin(w, b, r):
            """Omega x r with Omega = column b of the (3, n) table w."""
            W0, W1, W2 = w[0, b], w[1, b], w[2, b]
            return (W1 * r[2] - W2 * r[1], W2 * r[0] - W0 * r[2], W0 * r[1] - W1 * r[0])

        @_jit
        def store(a, i, v):
            a[0, i] = v[0]
            a[1, i] = v[1]
            a[2, i] = v[2]

        @_jit
        def tup(a):
            return (a[0], a[1], a[2])

        @_jit
        def zero():
            return (0.0, 0.0, 0.0)

        @_jit
        def disp(xi, xj, length, per):
            """Minimum-image x_j - x_i (= x_ji); length and per are tuples (box edges, periodic)."""
            return (minimum_image(xj[0] - xi[0], length[0], per[0]),
                    minimum_image(xj[1] - xi[1], length[1], per[1]),
                    minimum_image(xj[2] - xi[2], length[2], per[2]))

        @_jit
        def dot(a, b):
            return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]

        @_jit
        def axpy(s, a, b):
            return (b[0] + s * a[0], b[1] + s * a[1], b[2] + s * a[2])

        @_jit
        def scale(s, a):
            return (s * a[0], s * a[1], s * a[2])

        @_jit
        def mzero():
            return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

        @_jit
        def identity():
            return (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)

        @_jit
        def outer_axpy(s, a, b, M):
            return (M[0] + s * a[0] * b[0], M[1] + s * a[0] * b[1], M[2] + s * a[0] * b[2],
                    M[3] + s * a[1] * b[0], M[4] + s * a[1] * b[1], M[5] + s * a[1] * b[2],
                    M[6] + s * a[2] * b[0], M[7] + s * a[2] * b[1], M[8] + s * a[2] * b[2])

        @_jit
        def matvec(M, v):
            return (M[0] * v[0] + M[1] * v[1] + M[2] * v[2],
                    M[3] * v[0] + M[4] * v[1] + M[5] * v[2],
                    M[6] * v[0] + M[7] * v[1] + M[8] * v[2])

        @_jit
        def mmul_t(A, B):
            """A B^T (row-major 3x3)."""
            return (A[0] * B[0] + A[1] * B[1] + A[2] * B[2],
                    A[0] * B[3] + A[1] * B[4] + A[2] * B[5],
                    A[0] * B[6] + A[1] * B[7] + A[2] * B[8],
                    A[3] * B[0] + A[4] * B[1] + A[5] * B[2],
                    A[3] * B[3] + A[4] * B[4] + A[5] * B[5],
                    A[3] * B[6] + A[4] * B[7] + A[5] * B[8],
                    A[6] * B[0] + A[7] * B[1] + A[8] * B[2],
                    A[6] * B[3] + A[7] * B[4] + A[8] * B[5],
                    A[6] * B[6] + A[7] * B[7] + A[8] * B[8])

        @_jit
        def sym(M):
            """(M + M^T) / 2."""
            a = 0.5 * (M[1] + M[3])
            b = 0.5 * (M[2] + M[6])
            c = 0.5 * (M[5] + M[7])
            return (M[0], a, b, a, M[4], c, b, c, M[8])

        @_jit
        def trace(M):
            return M[0] + M[4] + M[8]

        @_jit
        def curl(G):
            """Curl of the field whose gradient is G (G[a*3 + b] = d u_a / d x_b)."""
            return (G[7] - G[5], G[2] - G[6], G[3] - G[1])

        @_jit
        def mload(a, i):
            return (a[0, i], a[1, i], a[2, i], a[3, i], a[4, i], a[5, i], a[6, i], a[7, i], a[8, i])

        @_jit
        def mstore(a, i, M):
            for k in range(9):
                a[k, i] = M[k]

        @_jit
        def det(M):
            return (M[0] * (M[4] * M[8] - M[5] * M[7]) + M[1] * (M[5] * M[6] - M[3] * M[8])
                    + M[2] * (M[3] * M[7] - M[4] * M[6]))

        @_jit
        def sym_eigenvalues_above(M, t):
            """Whether every eigenvalue of S = (M + M^T)/2 exceeds t: the leading principal
            minors of S - t I are all positive (Sylvester's criterion; no trigonometry, so it
            compiles to call-free PTX)."""
            a, e, f = M[0] - t, M[4] - t, M[8] - t
            s01, s02, s12 = 0.5 * (M[1] + M[3]), 0.5 * (M[2] + M[6]), 0.5 * (M[5] + M[7])
            m2 = a * e - s01 * s01
            m3 = a * (e * f - s12 * s12) - s01 * (s01 * f - s12 * s02) + s02 * (s01 * s12 - e * s02)
            return a > 0.0 and m2 > 0.0 and m3 > 0.0

        @_jit
        def sym_min_eigenvalue(M):
            """The smallest eigenvalue of the symmetric part S = (M + M^T)/2.  With q = tr S / 3
            and p = sqrt(tr (S - q I)^2 / 6), the eigenvalues of B = (S - q I) / p are the roots
            of f(x) = -x^3 + 3x + 2r, r = det B / 2 in [-1, 1] (Smith 1961, Commun. ACM 4), all
            real and in [-2, 2].  Newton's iteration from x = -2 rises monotonically to the
            smallest and never passes it: below it the step -f/f' = -1 / sum_k 1/(x - x_k) is
            positive and at most x_1 - x (quadratic convergence at a simple root, by 1/2 per
            step at the double root r = -1).  Arithmetic and sqrt only: no trigonometric calls in
            the kernels' PTX.  The normalisation keeps a near-isotropic S (the bulk of the
            fluid) well conditioned."""
            s01, s02, s12 = 0.5 * (M[1] + M[3]), 0.5 * (M[2] + M[6]), 0.5 * (M[5] + M[7])
            off = s01 * s01 + s02 * s02 + s12 * s12
            q = (M[0] + M[4] + M[8]) / 3.0
            if off == 0.0:
                return min(M[0], min(M[4], M[8]))
            a, e, f = M[0] - q, M[4] - q, M[8] - q
            p = math.sqrt((a * a + e * e + f * f + 2.0 * off) / 6.0)
            # det((S - q I) / p) / 2, clamped to [-1, 1] against round-off
            r = (a * (e * f - s12 * s12) - s01 * (s01 * f - s12 * s02)
                 + s02 * (s01 * s12 - e * s02)) / (2.0 * p * p * p)
            r = min(1.0, max(-1.0, r))
            x = -2.0
            for _ in range(100):
                fx = (3.0 - x * x) * x + 2.0 * r
                dfx = 3.0 - 3.0 * x * x
                if fx <= 0.0 or dfx >= 0.0:
                    break                      # at the root, to round-off
                step = -fx / dfx
                if not x + step > x:
                    break
                x += step
            return q + p * x

        @_jit
        def inverse(M, tiny):
            """Inverse of a 3x3 matrix (adjugate / det); the identity when |det| <= tiny."""
            c00 = M[4] * M[8] - M[5] * M[7]
            c01 = M[5] * M[6] - M[3] * M[8]
            c02 = M[3] * M[7] - M[4] * M[6]
            d = M[0] * c00 + M[1] * c01 + M[2] * c02
            if abs(d) <= tiny:
                return (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
            r = 1.0 / d
            return (c00 * r, (M[2] * M[7] - M[1] * M[8]) * r, (M[1] * M[5] - M[2] * M[4]) * r,
                    c01 * r, (M[0] * M[8] - M[2] * M[6]) * r, (M[2] * M[3] - M[0] * M[5]) * r,
                    c02 * r, (M[1] * M[6] - M[0] * M[7]) * r, (M[0] * M[4] - M[1] * M[3]) * r)
    else:
        raise ValueError(f"DIM must be 2 or 3, got {DIM}")

    ns = namespace(f"lesph.vec.ops{DIM}",
                   {k: f for k, f in locals().items() if callable(f) and not k.startswith("_")})
    ns.DIM = DIM
    return ns


def namespace(name: str, functions: dict) -> types.ModuleType:
    """A module object holding ``functions``: Numba resolves attribute access on a module
    captured by a closure (``v.dot(a, b)`` inside a body), not on other Python objects."""
    m = types.ModuleType(name)
    for k, f in functions.items():
        setattr(m, k, f)
    return m
