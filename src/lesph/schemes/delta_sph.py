"""delta-SPH (Antuono et al. 2010, 2012; Marrone et al. 2011): linear EOS, the delta-SPH density
diffusion, symmetric pressure and Monaghan-Gingold viscosity   [docs/physics.md §4].

Continuity  d rho_i/dt = -rho_i sum_j u_ji . grad_i W_ij V_j
                         + 2 delta h c0 sum_j psi_ij . grad_i W_ij V_j       (psi of Headway eq. 19)
Momentum    du_i/dt    = -(1/rho_i) sum_j (p_j + p_i) grad_i W_ij V_j
                         + (rho0/rho_i) K nu sum_j pi_ij grad_i W_ij V_j
Kinematics  dx_i/dt    = u_i,   p_i = c0^2 (rho_i - rho0)

One right-hand side is three passes (STAGES below):

1. ``eos``               p_i, V_i
2. ``density_gradient``  <grad rho>^L_i = L_i sum_j (rho_j - rho_i) grad_i W_ij V_j  [Headway eq. 20]
3. ``rates``             the rates pass of the delta-SPH family with the constant
                         delta_ij = 2 delta h c0 and alpha_ij = nu
"""

from __future__ import annotations

from ..config import Param
from ..operators import DensityGradientIn, DensityGradientOut, density_gradient_body
from ..physics.density_diffusion import delta_sph_coefficient
from ..physics.momentum import monaghan_gingold_K
from .base import EOS, Scheme
from . import rates
from .rates import rates_inputs
from ..gather import POWER, SCALAR, VECTOR, outputs
from .stages import Pass

RatesIn = rates_inputs("RatesIn", "u rho p V gL delta_ij rho0 nu K", __name__)
RatesOut = outputs("RatesOut", __name__, drho=SCALAR, acc=VECTOR, pw=POWER)
TERMS = ("continuity", "diffusion", "pressure", "viscous")


class DeltaSPH(Scheme):
    name = "delta_sph"
    label = "δ-SPH"
    PARAMS = {
        "delta": Param(float, 0.1, "delta-SPH diffusion coefficient delta  [docs/physics.md §4]",
                       lo=0.0),
    }
    TERMS = TERMS
    BUDGET_TERMS = TERMS
    WEIGHTED_TERMS = rates.TERMS
    STAGES = (
        EOS,
        Pass("density_gradient", lambda s, terms: density_gradient_body(s.dim),
             DensityGradientIn, DensityGradientOut, reads=("x", "rho", "V"),
             source="Headway eq. 20; docs/physics.md §2.2"),
        Pass("rates", lambda s, terms: rates.for_scheme(s, terms, False, True, True),
             RatesIn, RatesOut, reads=("x", "u", "rho", "p", "V", "gL"),
             reduce=(("power", "sum", "pw"),),
             source="Antuono et al. 2010, 2012; docs/physics.md §4"),
    )

    def constants(self):
        s = self.setup
        return {**super().constants(), "K": monaghan_gingold_K(s.dim),
                "delta_ij": delta_sph_coefficient(self.params["delta"], s.h, s.c0)}
