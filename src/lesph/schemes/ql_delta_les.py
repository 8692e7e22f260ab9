"""Quasi-Lagrangian delta-LES-SPH   [Headway eqs. 18-24; spec §2.2].

Continuity  d rho_i/dt = -rho_i sum_j [(u_j + du_j) - (u_i + du_i)] . grad_i W_ij V_j
                         + sum_j (rho_j du_j + rho_i du_i) . grad_i W_ij V_j
                         + sum_j delta_ij psi_ij . grad_i W_ij V_j
Momentum    du_i/dt    = -(1/rho_i) sum_j (p_j + p_i) grad_i W_ij V_j
                         + (rho0/rho_i) K sum_j alpha_ij pi_ij grad_i W_ij V_j
                         + (rho0/rho_i) sum_j [u_j (du_j . grad_i W_ij) + u_i (du_i . grad_i W_ij)] V_j
                         [+ T_i = -(rho0/rho_i) u_i sum_j (du_j - du_i) . grad_i W_ij V_j, off]
Kinematics  dx_i/dt    = u_i + du_i

alpha_ij = nu + harmonic mean of nu^T = (C_S ell)^2 ||D||, delta_ij = harmonic mean of
nu^delta = (C_delta ell)^2 ||D||, psi with the renormalised density gradient (eq. 19), du the
clamped particle-shifting velocity (eqs. 23-24), ell = R = 4 dx; all recomputed at every stage.
Passes: see :mod:`lesph.schemes.les_passes`.
"""

from ..config import Param
from .les_passes import LES_PARAMS, PASS2_TERMS, DeltaLESBase


class QLDeltaLES(DeltaLESBase):
    name = "ql_delta_les"
    SHIFTING = True
    RENORMALISED_PSI = True
    PARAMS = {
        **LES_PARAMS,
        "R_pst": Param(float, 0.2, "R of the shifting weight 1 + R (W/W(dx))^n  [Headway eq. 24]",
                       lo=0.0),
        "n_pst": Param(int, 4, "n of the shifting weight  [Headway eq. 24]", lo=1, hi=16),
        "divergence_correction": Param(bool, False, "add T_i = -(rho0/rho_i) u_i <div du>, the "
                                       "-u div(du) part of eq. (9) absent from eq. (18) "
                                       "[spec §2.4a]; not momentum-conservative"),
    }
    TERMS = PASS2_TERMS

    def default_terms(self):
        if self.params["divergence_correction"]:
            return PASS2_TERMS
        return tuple(t for t in PASS2_TERMS if t != "divergence_correction")
