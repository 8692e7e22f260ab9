"""Quasi-Lagrangian delta-LES-SPH of Antuono, Di Mascio, Marrone, Meringolo & Colagrossi, "Headway in
large-eddy-simulation within the SPH models" (the seed)   [docs/physics.md §2; Headway eqs. 18-24].

One right-hand side is three passes, in this order (STAGES below):

1. ``eos``         p_i = c0^2 (rho_i - rho0), V_i = m_i / rho_i                    [eq. 18]
2. ``closures``    one neighbour loop for B_i, the velocity and density gradients and the
                   shifting sum; per particle L_i = B_i^-1 and <grad rho>^L_i [eq. 20],
                   ||D_i|| from the renormalised velocity gradient, nu^T_i [eq. 16],
                   nu^delta_i [eq. 21], the clamped shifting velocity du_i [eqs. 23-24]
                   and the kinematics dx_i/dt = u_i + du_i [eq. 18];
                   reductions: max nu^T, max nu^delta (time-step limits)
3. ``rates``       continuity (transport velocity u + du, the flux div(rho du), the diffusion
                   delta_ij psi_ij with psi of eq. 19 and delta_ij the harmonic mean of nu^delta)
                   and momentum (pressure, viscous + eddy viscosity alpha_ij = nu + harmonic
                   mean of nu^T, the shifting term div(u (x) du)) [eq. 18];
                   with the budget, the power of every term; reduction: the sum of the powers

The optional -u div(du) term of the continuous eq. (9), absent from eq. (18), is the term
``divergence_correction`` (off by default: not momentum-conservative).  Every closure is
recomputed at every Runge-Kutta stage.
"""

from __future__ import annotations

from ..config import Param
from ..gather import POWER, SCALAR, VECTOR, inputs, outputs
from .les import LES_PARAMS, DeltaLESBase, closures_body
from .base import EOS
from . import rates
from .rates import BUDGET_COLUMNS, TERMS, rates_inputs
from .shifting import N_PST, R_PST, shifting_constants
from .stages import Pass

ClosuresIn = inputs("ClosuresIn", "u rho V C_S C_T C_delta ell Ma c0 U_max R_pst W_dx",
                    __name__)
ClosuresOut = outputs("ClosuresOut", __name__, D_norm=SCALAR, nu_t=SCALAR, nu_delta=SCALAR,
                      gL=VECTOR, du=VECTOR, dxdt=VECTOR)
RatesIn = rates_inputs("RatesIn", "u du rho p V gL D_norm nu_t C_S C_delta ell rho0 nu K",
                       __name__)
RatesOut = outputs("RatesOut", __name__, drho=SCALAR, acc=VECTOR, pw=POWER)


class QLDeltaLES(DeltaLESBase):
    name = "ql_delta_les"
    label = "QL-δ-LES-SPH"
    PARAMS = {
        **LES_PARAMS,
        "R_pst": Param(float, R_PST, "R_pst of the shifting weight 1 + R_pst (W/W(dx))^n_pst  "
                       "[Headway eq. 24]", lo=0.0),
        "n_pst": Param(int, N_PST, "n_pst of the shifting weight  [Headway eq. 24]", lo=1, hi=16),
        "shift_scale": Param(float, 1.0, "f, the shifting's speed as a fraction of the case's "
                             "reference speed U = Ma c0: du_hat = -f Ma ell c0 sum_j [...] and the "
                             "clamp f U_max/2 (1: Headway eqs. 23-24; still water, whose U is the "
                             "wave speed sqrt(g H), may take less: docs/physics.md §11.5)",
                             lo=0.0, lo_open=True, hi=1.0),
        "divergence_correction": Param(bool, False, "add T_i = -(rho0/rho_i) u_i <div du>, the "
                                       "-u div(du) part of eq. (9) absent from eq. (18) "
                                       "[docs/physics.md §2.5]; not momentum-conservative"),
    }
    TERMS = TERMS
    BUDGET_TERMS = BUDGET_COLUMNS
    WEIGHTED_TERMS = rates.TERMS
    RATES = ("dxdt", "acc", "drho")
    SNAPSHOT = {**DeltaLESBase.SNAPSHOT, "du": "delta_u"}
    STAGES = (
        EOS,
        Pass("closures", lambda s, terms: closures_body(
                 s.dim, True, True, s.params["n_pst"], s.params["sgs_model"]),
             ClosuresIn, ClosuresOut, reads=("x", "u", "rho", "V"),
             reduce=(("nu_t_max", "max", "nu_t"), ("nu_delta_max", "max", "nu_delta")),
             source="Headway eqs. 16, 18, 20, 21, 23, 24; docs/physics.md §2.1-2.4"),
        Pass("rates", lambda s, terms: rates.for_scheme(s, terms, True, True, False),
             RatesIn, RatesOut, reads=("x", "u", "du", "rho", "p", "V", "gL", "D_norm"),
             reduce=(("power", "sum", "pw"),),
             source="Headway eqs. 18, 19, 21; docs/physics.md §2.1-2.2, §7"),
    )

    def constants(self):
        # the shifting velocity's scales [Headway eqs. 23-24], both times shift_scale
        return {**super().constants(),
                **shifting_constants(self.setup, self.params["shift_scale"],
                                     self.params["R_pst"])}

    def default_terms(self):
        if self.params["divergence_correction"]:
            return TERMS
        return tuple(t for t in TERMS if t != "divergence_correction")
