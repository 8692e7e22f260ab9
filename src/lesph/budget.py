"""Energy budget: the "heats" Q_X = -int_0^t P_X dt' of the groups of terms   [docs/physics.md §7].

Every scheme reports the power P of each of its BUDGET_TERMS (computed in its pair loop); the
time loop integrates them with the RK weights.  Groups (the seed's notation, plus what the seed
does not report):

    Q_nu     physical viscosity                  P_nu    (viscous)
    Q_T      LES eddy viscosity / SPS stress     P_T     (turbulent, sps)
    Q_delta  density diffusion                   P_delta (diffusion)
    Q_PST    particle-shifting terms             P_PST   (du part of continuity, shifting
                                                          flux and momentum, T_i)
    Q_p      pressure work + u-part of continuity: exactly 0 in the semi-discrete delta-SPH
             forms (the symmetric pressure term cancels -rho div u); not for SPS, whose mass-flux
             continuity is not the dual of its pressure term
    Q_filter energy removed by a density filter outside the right-hand side (SPS Shepard)
    Q_g      minus the work of the body force g    P_g     (body_force, cases with walls:
             P_g = sum_f m_f u_f . g, so Q_g = E_P(t) - E_P(0) with the potential energy
             E_P = -sum_f m_f g . x_f; 0 without walls)

Closure [docs/physics.md §7]: E_K + E_C + sum_X Q_X - (E_K + E_C)(0) = 0 up to the time-integration
error.  Units: J (J/m per unit depth in 2D), like E_K.
"""

from __future__ import annotations

import numpy as np

GROUPS = {
    "Q_nu": ("viscous",),
    "Q_T": ("turbulent", "sps"),
    "Q_delta": ("diffusion",),
    "Q_PST": ("continuity_shift", "shifting_flux", "shifting_momentum", "divergence_correction"),
    "Q_p": ("pressure", "continuity"),
    "Q_g": ("body_force",),
}
HEATS = tuple(GROUPS) + ("Q_filter",)


def group_of(term: str) -> str:
    for g, terms in GROUPS.items():
        if term in terms:
            return g
    raise KeyError(f"budget term {term!r} belongs to no heat group")


def heats(work, budget_terms, q_filter=0.0) -> dict[str, float]:
    """Q per group from the time-integrated powers ``work[q] = int P_{budget_terms[q]} dt``."""
    out = dict.fromkeys(HEATS, 0.0)
    for w, t in zip(np.asarray(work, dtype=float), budget_terms):
        out[group_of(t)] -= float(w)
    out["Q_filter"] = float(q_filter)
    return out


def closure_residual(E_K, E_C, Q: dict, E0) -> float:
    """E_K + E_C + sum Q - E(0): what the budget fails to account for (J)."""
    return E_K + E_C + sum(Q.values()) - E0
