"""Brute-force NumPy evaluations of every scheme's right-hand side, written from the equations
of docs/physics.md and nothing of lesph's (no body, term function, kernel or neighbour table).

All N^2 pairs (i, j) of the periodic box are formed, in blocks of rows, with the minimum
image; the pairs with 0 < r < R are kept in a flat list, and every SPH sum over j is a sum over
that list (``np.bincount``).  Each evaluation returns a dict: the closures of the first pass
(``D_norm``, ``nu_t``, ``nu_delta``, ``du``, ``gL``, ``S_norm``, ``tau_over_rho``) and, per
term of the scheme, its contributions ``terms[("dudt", term)]`` (dim, n) and
``terms[("drhodt", term)]`` (n,); ``dxdt`` is the particle velocity.
"""

from __future__ import annotations

import math

import numpy as np

BLOCK = 256


def wendland(r, h, dim):
    """W and F = W'/r of the Wendland C2 kernel, W = a_d (1 - q/2)^4 (1 + 2q), q = r/h < 2."""
    a = 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h ** 3)
    q = r / h
    t = np.clip(1.0 - 0.5 * q, 0.0, None)
    return a * t ** 4 * (1.0 + 2.0 * q), -5.0 * a / (h * h) * t ** 3


class Pairs:
    """The pairs 0 < |x_ji| < R = 2h of the periodic box [0, L): rows i, columns j, x_ji
    (dim, npairs), r^2, W, F and grad_i W_ij = -F x_ji."""

    def __init__(self, x, L, h):
        dim, n = x.shape
        R2 = (2.0 * h) ** 2
        I, J, D = [], [], []
        for s in range(0, n, BLOCK):
            rows = np.arange(s, min(n, s + BLOCK))
            d = x[:, None, :] - x[:, rows, None]               # x_j - x_i, (dim, b, N)
            d -= L[:, None, None] * np.round(d / L[:, None, None])
            r2 = (d * d).sum(axis=0)
            bi, bj = np.nonzero((r2 < R2) & (r2 > 0.0))
            I.append(rows[bi])
            J.append(bj)
            D.append(d[:, bi, bj])
        self.n, self.dim = n, dim
        self.i, self.j = np.concatenate(I), np.concatenate(J)
        self.x_ji = np.concatenate(D, axis=1)
        self.r2 = (self.x_ji ** 2).sum(axis=0)
        self.W, self.F = wendland(np.sqrt(self.r2), h, dim)
        self.gradW = -self.F * self.x_ji

    def sum(self, w):
        """sum_j w_ij per particle i, for pair values w (npairs,) or (k, npairs)."""
        w = np.asarray(w)
        if w.ndim == 1:
            return np.bincount(self.i, weights=w, minlength=self.n)
        return np.stack([self.sum(c) for c in w])

    def dot(self, a):
        """a_ij . grad_i W_ij for pair vectors a (dim, npairs)."""
        return (a * self.gradW).sum(axis=0)


def harmonic(a, b):
    s = a + b
    return np.where(s > 0, 2.0 * a * b / np.where(s > 0, s, 1.0), 0.0)


def strain(G):
    """(||D||, D) per particle of a velocity gradient G (n, d, d), D = (G + G^T)/2."""
    D = 0.5 * (G + np.transpose(G, (0, 2, 1)))
    return np.sqrt(2.0 * (D * D).sum(axis=(1, 2))), D


def tensor_sum(P, a, b):
    """sum_j a_ij (x) b_ij as (n, dim, dim) for pair vectors a, b (dim, npairs)."""
    d = P.dim
    return np.stack([P.sum(a[r] * b[c]) for r in range(d) for c in range(d)],
                    axis=1).reshape(P.n, d, d)


def sgs_rate(G, model):
    """The subgrid model's rate D_m of each particle's gradient G (n, d, d), by NumPy (the
    singular values by LAPACK's SVD): docs/physics.md §2.6."""
    n, d, _ = G.shape
    g = np.zeros((n, 3, 3))
    g[:, :d, :d] = G
    S = 0.5 * (g + np.transpose(g, (0, 2, 1)))
    if model == "wale":
        g2 = g @ g
        Sd = 0.5 * (g2 + np.transpose(g2, (0, 2, 1))) \
            - np.trace(g2, axis1=1, axis2=2)[:, None, None] / 3.0 * np.eye(3)
        a, b = (Sd * Sd).sum(axis=(1, 2)), (S * S).sum(axis=(1, 2))
        return a ** 1.5 / (b ** 2.5 + a ** 1.25)
    if model == "vreman":
        alpha = np.transpose(g, (0, 2, 1))                  # alpha_ij = du_j / dx_i
        beta = np.transpose(alpha, (0, 2, 1)) @ alpha
        B = sum(beta[:, p, p] * beta[:, q, q] - beta[:, p, q] ** 2
                for p, q in ((0, 1), (0, 2), (1, 2)))
        return np.sqrt(np.maximum(B, 0.0) / (alpha * alpha).sum(axis=(1, 2)))
    s = np.linalg.svd(g, compute_uv=False)
    return s[:, 2] * (s[:, 0] - s[:, 1]) * (s[:, 1] - s[:, 2]) / s[:, 0] ** 2


def delta_family(P, u, rho, m, c, shifting, corrected_psi, constant_delta):
    """delta-SPH (constant_delta), delta-LES-SPH (neither) and the quasi-Lagrangian
    delta-LES-SPH (shifting, corrected_psi) on the pairs P.  c: constants (h, dx, rho0, c0,
    nu, C_S, C_delta, R_pst, n_pst, U, delta)."""
    dim, n, i, j = P.dim, P.n, P.i, P.j
    h = c["h"]
    ell = 2.0 * h                                   # ell = R, the kernel radius
    V = m / rho
    p = c["c0"] ** 2 * (rho - c["rho0"])
    K = 2.0 * (dim + 2)
    g = P.gradW
    # first pass: B_i, the raw gradients, the shifting sum
    B = tensor_sum(P, P.x_ji * V[j], g)
    Gr = tensor_sum(P, (u[:, j] - u[:, i]) * V[j], g)
    grho = P.sum(g * ((rho[j] - rho[i]) * V[j]))
    W_dx, _ = wendland(np.array(c["dx"]), h, dim)
    S = P.sum(g * ((1.0 + c["R_pst"] * (P.W / W_dx) ** c["n_pst"]) * V[j]))
    Linv = np.linalg.inv(B)
    G = Gr @ np.transpose(Linv, (0, 2, 1))          # G[a, b] = sum (u_j - u_i)_a (L grad W)_b V_j
    D_norm, _ = strain(G)
    model = c.get("sgs_model", "smagorinsky")
    nu_t = (c["C_S"] * ell) ** 2 * (D_norm if model == "smagorinsky" else
                                    c["kappa2"] * sgs_rate(G, model))
    nu_d = (c["C_delta"] * ell) ** 2 * D_norm
    gL = np.einsum("iab,bi->ai", Linv, grho) if corrected_psi else np.zeros((dim, n))
    du = np.zeros((dim, n))
    if shifting:
        du_hat = -(c["U"] / c["c0"]) * ell * c["c0"] * S
        norm = np.sqrt((du_hat * du_hat).sum(axis=0))
        du = np.where(norm > 0, np.minimum(norm, 0.5 * c["U"]) / np.where(norm > 0, norm, 1.0),
                      0.0) * du_hat
    # second pass: the terms of continuity and momentum
    v = u + du                                      # the transport velocity
    x_ji, inv_r2 = P.x_ji, 1.0 / P.r2
    terms = {("drhodt", "continuity"): P.sum(-rho[i] * P.dot(v[:, j] - v[:, i]) * V[j]),
             ("drhodt", "shifting_flux"): P.sum((rho[j] * P.dot(du[:, j])
                                                 + rho[i] * P.dot(du[:, i])) * V[j])}
    psi = (rho[j] - rho[i]) - 0.5 * ((gL[:, i] + gL[:, j]) * x_ji).sum(axis=0)
    delta_ij = 2.0 * c["delta"] * h * c["c0"] if constant_delta else harmonic(nu_d[i], nu_d[j])
    terms[("drhodt", "diffusion")] = P.sum(delta_ij * psi * (x_ji * g).sum(axis=0) * inv_r2
                                           * V[j])
    terms[("dudt", "pressure")] = P.sum(-(p[j] + p[i]) / rho[i] * V[j] * g)
    pi = ((u[:, j] - u[:, i]) * x_ji).sum(axis=0) * inv_r2
    visc = {"monaghan_gingold": c["rho0"] / rho[i] * K * pi * V[j] * g,
            # Morris: 2 (rho0/rho_i) sum_j u_ji (x_ji . grad_i W) / r^2 V_j
            "morris": 2.0 * c["rho0"] / rho[i] * (x_ji * g).sum(axis=0) * inv_r2 * V[j]
            * (u[:, j] - u[:, i])}
    terms[("dudt", "viscous")] = P.sum(
        c["nu"] * visc[c.get("viscous_operator", "monaghan_gingold")])
    terms[("dudt", "turbulent")] = P.sum(
        harmonic(nu_t[i], nu_t[j]) * visc[c.get("eddy_operator", "monaghan_gingold")])
    f = c["rho0"] / rho[i] * V[j]
    terms[("dudt", "shifting_momentum")] = P.sum(f * (u[:, j] * P.dot(du[:, j])
                                                      + u[:, i] * P.dot(du[:, i])))
    terms[("dudt", "divergence_correction")] = -u * (c["rho0"] / rho) * P.sum(
        P.dot(du[:, j] - du[:, i]) * V[j])
    return {"D_norm": D_norm, "nu_t": nu_t, "nu_delta": nu_d, "du": du, "gL": gL,
            "dxdt": u + du, "terms": terms}


def sps(P, u, rho, m, c):
    """SPS of Dalrymple & Rogers 2006 with the Lo-Shao laminar viscosity (docs/physics.md §5)."""
    dim, i, j = P.dim, P.i, P.j
    h = c["h"]
    V = m / rho
    p = c["c0"] ** 2 * (rho - c["rho0"])
    Delta = c["dx"] / math.sqrt(dim)
    g = P.gradW
    G = tensor_sum(P, (u[:, j] - u[:, i]) * V[j], g)            # plain difference gradient
    S_norm, Sd = strain(G)
    nu_t = (c["C_s"] * Delta) ** 2 * S_norm
    tr = np.trace(Sd, axis1=1, axis2=2)
    tau = (2.0 * nu_t[:, None, None] * Sd - (2.0 / 3.0) * (nu_t * tr + c["C_I"] * Delta ** 2
                                                            * S_norm ** 2)[:, None, None]
           * np.eye(dim)[None])                                  # tau / rho
    A = tau / rho[:, None, None]                                 # tau / rho^2
    u_ij = u[:, i] - u[:, j]
    eta2 = 0.01 * h * h if c.get("viscous_operator", "lo_shao") == "lo_shao" else 0.0
    cv = 4.0 * c["nu"] * m[j] * (-(P.x_ji * g).sum(axis=0)) / ((rho[i] + rho[j]) * (P.r2 + eta2))
    t = np.einsum("pab,bp->ap", A[i], g) + np.einsum("pab,bp->ap", A[j], g)
    terms = {("drhodt", "continuity"): P.sum(m[j] * P.dot(u_ij)),
             ("dudt", "pressure"): P.sum(-(p[j] + p[i]) / rho[i] * V[j] * g),
             ("dudt", "viscous"): P.sum(cv * u_ij),
             ("dudt", "sps"): P.sum(m[j] * t)}
    return {"S_norm": S_norm, "nu_t": nu_t, "tau_over_rho": tau, "dxdt": u, "terms": terms}
