"""Global diagnostics of a particle state (serial loops: deterministic for any thread count)."""

from __future__ import annotations

import numba as nb
import numpy as np

from .physics.eos import compressible_energy_i


@nb.njit(cache=True)
def _sums(u, rho, m, rho0, c0):
    dim, n = u.shape
    ek = 0.0
    ec = 0.0
    mu_abs = 0.0
    umax2 = 0.0
    P = np.zeros(dim)
    rmin = np.inf
    rmax = -np.inf
    for i in range(n):
        u2 = 0.0
        for a in range(dim):
            u2 += u[a, i] * u[a, i]
            P[a] += m[i] * u[a, i]
        ek += 0.5 * m[i] * u2
        ec += m[i] * compressible_energy_i(rho[i], rho0, c0)
        mu_abs += m[i] * np.sqrt(u2)
        if u2 > umax2:
            umax2 = u2
        if rho[i] < rmin:
            rmin = rho[i]
        if rho[i] > rmax:
            rmax = rho[i]
    return ek, ec, P, mu_abs, np.sqrt(umax2), rmin, rmax


def summary(u, rho, m, rho0, c0) -> dict:
    """Kinetic energy E_K = 1/2 sum m|u|^2, compressible energy E_C = sum m e(rho) [spec §9.1],
    total momentum P = sum m u, sum m|u| (the scale for momentum errors), max|u|, density range."""
    ek, ec, P, mu_abs, umax, rmin, rmax = _sums(u, rho, m, rho0, c0)
    out = {"E_K": ek, "E_C": ec}
    for a, c in enumerate("xyz"[: u.shape[0]]):
        out[f"P_{c}"] = float(P[a])
    out.update({"sum_m_abs_u": mu_abs, "u_max": umax, "rho_min": rmin, "rho_max": rmax})
    return out


def first_bad_particle(x, u, rho, rho0, band):
    """(index, reason) of the first non-finite or out-of-band particle, or (None, '')."""
    fin = np.isfinite(x).all(axis=0) & np.isfinite(u).all(axis=0) & np.isfinite(rho)
    if not fin.all():
        i = int(np.flatnonzero(~fin)[0])
        return i, "non-finite position, velocity or density"
    dev = np.abs(rho / rho0 - 1.0)
    if (dev > band).any():
        i = int(np.argmax(dev))
        return i, f"density rho = {rho[i]:.6g} outside rho0 (1 +- {band:g})"
    return None, ""


def vorticity(x, u, V, nlist, h):
    """Vorticity from the renormalised velocity gradient G_ab = <d u_a / d x_b>^L [Headway eq. 20]:
    omega = G_yx - G_xy in 2D (shape (n,)), omega = curl u in 3D (shape (3, n)); units 1/s."""
    from .operators import renormalised_gradient
    G = [renormalised_gradient(x, V, np.ascontiguousarray(u[a]), nlist, h)
         for a in range(u.shape[0])]
    if u.shape[0] == 2:
        return G[1][0] - G[0][1]
    return np.stack([G[2][1] - G[1][2], G[0][2] - G[2][0], G[1][0] - G[0][1]])


def enstrophy(omega, V):
    """Enstrophy Z = 1/2 sum_i V_i |omega_i|^2 (m^2/s^2 per unit depth in 2D); the standard
    definition, not given in the seed."""
    w2 = omega * omega if omega.ndim == 1 else (omega * omega).sum(axis=0)
    return 0.5 * float(np.dot(V, w2))
