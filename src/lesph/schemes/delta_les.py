"""delta-LES-SPH of Di Mascio, Antuono, Colagrossi & Marrone 2017 (Phys. Fluids 29, 035102), the seed's
reference [2], as reconstructed in docs/physics.md §3.

Lagrangian (du = 0, dx/dt = u).  One right-hand side is three passes (STAGES below):

1. ``eos``       p_i = c0^2 (rho_i - rho0), V_i = m_i / rho_i
2. ``closures``  L_i = B_i^-1, ||D_i|| from the renormalised velocity gradient, nu^T_i, nu^delta_i
                 [Headway eqs. 16, 20, 21]; reductions: max nu^T, max nu^delta
3. ``rates``     continuity -rho_i sum_j u_ji . grad_i W_ij V_j plus the second-order density
                 diffusion sum_j delta_ij psi^MC_ij . grad_i W_ij V_j with the Molteni-Colagrossi
                 psi^MC = (rho_j - rho_i) x_ji / |x_ji|^2 (no gradient correction, the seed's
                 convention without the factor 2) and delta_ij the harmonic mean of nu^delta;
                 momentum as in ql_delta_les without the du term
"""

from __future__ import annotations

from ..gather import POWER, SCALAR, VECTOR, inputs, outputs
from .base import EOS
from .les import LES_PARAMS, DeltaLESBase, closures_body
from . import rates
from .rates import rates_inputs
from .stages import Pass

ClosuresIn = inputs("ClosuresIn", "u V C_S C_T C_delta ell", __name__)
ClosuresOut = outputs("ClosuresOut", __name__, D_norm=SCALAR, nu_t=SCALAR, nu_delta=SCALAR)
RatesIn = rates_inputs("RatesIn", "u rho p V D_norm nu_t C_S C_delta ell rho0 nu K", __name__)
RatesOut = outputs("RatesOut", __name__, drho=SCALAR, acc=VECTOR, pw=POWER)


class DeltaLES(DeltaLESBase):
    name = "delta_les"
    label = "δ-LES-SPH"
    PARAMS = dict(LES_PARAMS)
    TERMS = ("continuity", "diffusion", "pressure", "viscous", "turbulent")
    BUDGET_TERMS = TERMS
    WEIGHTED_TERMS = rates.TERMS
    STAGES = (
        EOS,
        Pass("closures", lambda s, terms: closures_body(
                 s.dim, False, False, SGS=s.params["sgs_model"]),
             ClosuresIn, ClosuresOut, reads=("x", "u", "V"),
             reduce=(("nu_t_max", "max", "nu_t"), ("nu_delta_max", "max", "nu_delta")),
             source="Headway eqs. 16, 20, 21; docs/physics.md §2.3, §3"),
        Pass("rates", lambda s, terms: rates.for_scheme(s, terms, False, False, False),
             RatesIn, RatesOut, reads=("x", "u", "rho", "p", "V", "D_norm"),
             reduce=(("power", "sum", "pw"),),
             source="Headway eq. 18 with du = 0 and psi^MC; docs/physics.md §3"),
    )
