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

With ``shifting`` on, the particles move with u + du, du the shifting velocity of the particle
shifting technique (Sun et al. 2017, the delta-plus-SPH; Headway eqs. 23-24, computed in the
``density_gradient`` pass from the same neighbour loop), in the quasi-Lagrangian form of Headway
eq. (18): the continuity term takes the transport velocity u + du and the rates add the
shifting's mass flux and momentum terms, exactly as in ql_delta_les without its LES closures
[docs/physics.md §4.1].  Without it the Lagrangian particles of a lid-driven cavity cluster at
the lid's corners and enter its walls (§11.5).
"""

from __future__ import annotations

from functools import lru_cache

from ..config import Param
from ..kernels import kernel_radius
from ..operators import (DensityGradientIn, DensityGradientOut, density_gradient_body,
                         gradient_pass, sph_operators)
from ..physics.density_diffusion import delta_sph_coefficient
from ..physics.momentum import monaghan_gingold_K
from ..vec import vector_ops
from .base import EOS, Scheme
from . import rates
from .rates import rates_inputs
from .shifting import N_PST, R_PST, shifting_constants, shifting_velocity
from ..gather import POWER, SCALAR, VECTOR, inline, inputs, outputs
from .stages import Pass

RatesIn = rates_inputs("RatesIn", "u rho p V gL delta_ij rho0 nu K", __name__)
RatesOut = outputs("RatesOut", __name__, drho=SCALAR, acc=VECTOR, pw=POWER)
TERMS = ("continuity", "diffusion", "pressure", "viscous")
# with shifting: the du terms of the rates pass and the du part of the continuity term's power
SHIFT_TERMS = ("shifting_flux", "shifting_momentum")
GradientShiftIn = inputs("GradientShiftIn", "u rho V ell Ma c0 U_max R_pst W_dx", __name__)
GradientShiftOut = outputs("GradientShiftOut", __name__, gL=VECTOR, du=VECTOR, dxdt=VECTOR)
ShiftRatesIn = rates_inputs("ShiftRatesIn", "u du rho p V gL delta_ij rho0 nu K", __name__)


@lru_cache(maxsize=None)
def gradient_shift_body(DIM):
    """The ``density_gradient`` pass with shifting: gL_i as :func:`density_gradient_body`, and
    from the same loop du_i (:func:`lesph.schemes.shifting.shifting_velocity`) and
    dx_i/dt = u_i + du_i."""
    v = vector_ops(DIM)
    op = sph_operators(DIM)
    shift = shifting_velocity(DIM)

    @inline
    def finish(i, c, acc, P, O):
        B, G, grho, S = acc
        v.store(O.gL, i, op.renormalised(op.correction_inverse(B), grho))
        du_i = shift(S, P)
        v.store(O.du, i, du_i)
        v.store(O.dxdt, i, v.axpy(1.0, du_i, v.load(P.u, i)))

    return gradient_pass(DIM, finish, "delta_sph.gradient_shift", "gL,du", DENSITY=True,
                         SHIFTING=True, N_PST=N_PST)


_SOURCE = "Antuono et al. 2010, 2012; docs/physics.md §4"
STAGES = (
    EOS,
    Pass("density_gradient", lambda s, terms: density_gradient_body(s.dim),
         DensityGradientIn, DensityGradientOut, reads=("x", "rho", "V"),
         source="Headway eq. 20; docs/physics.md §2.2"),
    Pass("rates", lambda s, terms: rates.for_scheme(s, terms, False, True, True),
         RatesIn, RatesOut, reads=("x", "u", "rho", "p", "V", "gL"),
         reduce=(("power", "sum", "pw"),), source=_SOURCE),
)
SHIFT_STAGES = (
    EOS,
    Pass("density_gradient", lambda s, terms: gradient_shift_body(s.dim),
         GradientShiftIn, GradientShiftOut, reads=("x", "rho", "V"),
         source="Headway eqs. 20, 23-24; Sun et al. 2017; docs/physics.md §2.2, §2.4, §4.1"),
    Pass("rates", lambda s, terms: rates.for_scheme(s, terms, True, True, True),
         ShiftRatesIn, RatesOut, reads=("x", "u", "du", "rho", "p", "V", "gL"),
         reduce=(("power", "sum", "pw"),), source=_SOURCE + ", §4.1; Headway eq. 18"),
)


class DeltaSPH(Scheme):
    name = "delta_sph"
    label = "δ-SPH"
    PARAMS = {
        "delta": Param(float, 0.1, "delta-SPH diffusion coefficient delta  [docs/physics.md §4]",
                       lo=0.0),
        "shifting": Param(bool, False, "move the particles with u + du, du the shifting velocity "
                          "of Headway eqs. 23-24 (the delta-plus-SPH of Sun et al. 2017), with "
                          "the shifting terms of Headway eq. 18  [docs/physics.md §4.1]"),
        "viscous_operator": rates.operator_param("viscous"),
    }
    TERMS = TERMS
    BUDGET_TERMS = TERMS
    WEIGHTED_TERMS = rates.TERMS
    STAGES = STAGES

    def __init__(self, params, setup, backend, halo=None):
        if params.get("shifting", False):
            # the quasi-Lagrangian stage list: the instance's, read by Scheme.__init__
            self.TERMS = TERMS + SHIFT_TERMS
            self.BUDGET_TERMS = self.TERMS + ("continuity_shift",)
            self.STAGES = SHIFT_STAGES
            self.RATES = ("dxdt", "acc", "drho")
            self.SNAPSHOT = {"du": "delta_u"}
        super().__init__(params, setup, backend, halo)

    def constants(self):
        s = self.setup
        c = {**super().constants(), "K": monaghan_gingold_K(s.dim),
             "delta_ij": delta_sph_coefficient(self.params["delta"], s.h, s.c0)}
        if self.params.get("shifting", False):
            c |= {"ell": kernel_radius(s.h), **shifting_constants(s, 1.0, R_PST)}
        return c
