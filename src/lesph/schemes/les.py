"""What the two delta-LES-SPH schemes share: their closures pass, parameters and time-step limit.

The closures pass is the gradient pass of :mod:`lesph.operators` (one neighbour loop for B_i,
the velocity gradient, the density gradient and the shifting sum) closed, per particle, by

    L_i = B_i^-1,  G^L_i = G_i L_i^T,  D_i = (G^L_i + G^L_i^T)/2            [Headway eq. 20]
    ||D_i|| = sqrt(2 D_i:D_i),  nu^T_i = (C_S ell)^2 ||D_i||                 [Headway eq. 16]
    nu^delta_i = (C_delta ell)^2 ||D_i||                                      [Headway eq. 21]
    <grad rho>^L_i = L_i sum_j (rho_j - rho_i) grad_i W_ij V_j              [Headway eq. 20]  (QL)
    du_hat_i = -Ma ell c0 S_i,  du_i = min(|du_hat_i|, U_max/2) du_hat_i/|du_hat_i|
                                                                       [Headway eqs. 23-24]  (QL)
    dx_i/dt = u_i + du_i   (particles move with the transport velocity)  [Headway eq. 18]   (QL)

with ell = R the kernel radius.  The velocity gradient is built from u (not u + du) and
renormalised [docs/physics.md §2.3].
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache

from ..config import Param
from ..gather import inline
from ..kernels import kernel_radius
from ..operators import gradient_pass, sph_operators
from ..physics.momentum import monaghan_gingold_K
from ..physics.timestep import dt_viscous
from ..physics.turbulence import (sigma_rate_i, smagorinsky_viscosity, strain_rate_norm_i,
                                  vreman_rate_i, wale_rate_i)
from ..vec import vector_ops
from .base import Scheme
from .rates import operator_param
from .shifting import shifting_velocity
from .stages import check_stages


# the subgrid-scale models of nu^T, and kappa_m^2: each model's (C_m / C_S)^2, set so that its
# mean dissipation nu^T ||D||^2 over isotropic velocity gradients (traceless 3 x 3 matrices of
# independent normal entries) equals the Smagorinsky model's at the same C_S and ell
# (tests/physics/test_turbulence.py recomputes them; the authors' own calibrations on turbulence
# fields: 10.6 for WALE [Nicoud & Ducros 1999], 2.5 for Vreman's [Vreman 2004])
SGS_MODELS = ("smagorinsky", "wale", "vreman", "sigma")
SGS_KAPPA2 = {"smagorinsky": 1.0, "wale": 13.0, "vreman": 2.72, "sigma": 71.8}


@lru_cache(maxsize=None)
def closures_body(DIM, SHIFTING, RENORMALISED_PSI, N_PST=4, SGS="smagorinsky"):
    """The closures pass.  Inputs: geometry, u, V, C_S, C_T, C_delta, ell; with
    RENORMALISED_PSI also rho (output gL); with SHIFTING also Ma, c0, U_max, R_pst, W_dx
    (outputs du, dxdt).  Outputs: D_norm, nu_t, nu_delta (, gL) (, du, dxdt).  ``SGS``: the
    model of nu^T (:data:`SGS_MODELS`; C_T = kappa_m C_S)."""
    MODEL = SGS_MODELS.index(SGS)
    v = vector_ops(DIM)
    op = sph_operators(DIM)
    store = v.store
    shift = shifting_velocity(DIM)

    @inline
    def finish(i, c, acc, P, O):
        B, G, grho, S = acc
        L_i = op.correction_inverse(B)
        G_L = op.renormalised_vector(G, L_i)
        D_norm = strain_rate_norm_i(v.sym(G_L))
        O.D_norm[i] = D_norm
        if MODEL == 0:
            O.nu_t[i] = smagorinsky_viscosity(P.C_S, P.ell, D_norm)
        else:
            if DIM == 2:                  # the 3D gradient of a plane flow
                g3 = (G_L[0], G_L[1], 0.0, G_L[2], G_L[3], 0.0, 0.0, 0.0, 0.0)
            else:
                g3 = G_L
            if MODEL == 1:
                rate = wale_rate_i(g3)
            elif MODEL == 2:
                rate = vreman_rate_i(g3)
            else:
                rate = sigma_rate_i(g3)
            O.nu_t[i] = smagorinsky_viscosity(P.C_T, P.ell, rate)
        O.nu_delta[i] = smagorinsky_viscosity(P.C_delta, P.ell, D_norm)
        if RENORMALISED_PSI:
            store(O.gL, i, op.renormalised(L_i, grho))
        if SHIFTING:
            du_i = shift(S, P)
            store(O.du, i, du_i)
            store(O.dxdt, i, v.axpy(1.0, du_i, c[0]))       # c[0] = u_i

    return gradient_pass(DIM, finish, "les.closures",
                         f"shifting={SHIFTING},renormalised_psi={RENORMALISED_PSI},sgs={SGS}",
                         CORRECTED=True, DENSITY=RENORMALISED_PSI, VELOCITY=True,
                         SHIFTING=SHIFTING, N_PST=N_PST)


class DeltaLESBase(Scheme):
    """Constants, the nu^delta time-step limit and snapshot fields of the delta-LES schemes."""

    SNAPSHOT = {"D_norm": "D_norm", "nu_t": "nu_t", "nu_delta": "nu_delta"}

    def __init__(self, params, setup, backend, halo=None):
        super().__init__(params, setup, backend, halo)
        if params["sgs_model"] != "smagorinsky":
            # the rates pass takes the pair's nu^T_ij from nu^T_i, nu^T_j (no longer (C_S
            # ell)^2 times the harmonic mean of ||D||): nu_t is read at the neighbours
            self.stages = tuple(replace(p, reads=p.reads + ("nu_t",)) if p.name == "rates"
                                else p for p in self.stages)
            check_stages(self.name, self.stages, self.consts)

    def constants(self):
        s, prm = self.setup, self.params
        return {**super().constants(),
                "C_S": prm["C_S"], "C_delta": prm["C_delta"],
                "C_T": prm["C_S"] * math.sqrt(SGS_KAPPA2[prm["sgs_model"]]),
                "ell": kernel_radius(s.h),               # ell = kernel radius R [Headway §2]
                "K": monaghan_gingold_K(s.dim)}

    def extra_dt_limits(self, cfl):
        # the nu^delta diffusion limit  [docs/physics.md §6.3]
        nu_d_max = float(self.scalars["nu_delta_max"])
        return {"diffusion": dt_viscous(self.params["C_d"], self.setup.h, nu_d_max)} \
            if nu_d_max > 0 else {}


LES_PARAMS = {
    "C_S": Param(float, 0.12, "Smagorinsky constant C_S of nu^T = (C_S ell)^2 ||D||  "
                 "[Headway eq. 16]; the other models' constants are kappa_m C_S", lo=0.0),
    "sgs_model": Param(str, "smagorinsky", "the subgrid model of nu^T = (kappa_m C_S ell)^2 "
                       "D_m: smagorinsky (the seed's, D = ||D||), wale, vreman or sigma (the "
                       "last three vanish in pure shear; sigma also in rotation and in any 2D "
                       "flow)  [docs/physics.md §2.6]", choices=SGS_MODELS),
    "viscous_operator": operator_param("viscous (nu)"),
    "eddy_operator": operator_param("turbulent (nu^T)"),
    "C_delta": Param(float, 1.5, "C_delta of nu^delta = (C_delta ell)^2 ||D||  [Headway eq. 21]",
                     lo=0.0),
    # 0.5, a 1.5x margin below where RK4 blows up on the decaying-turbulence case (between 0.75
    # and 1.0) at a quarter of the steps of 0.125 (validation/cfl, docs/numerics.md)
    "C_d": Param(float, 0.5, "C_d in the diffusion limit dt = C_d h^2 / max nu^delta "
                 "[docs/physics.md §6.3; value from validation/cfl]", lo=0.0, lo_open=True,
                 hi=10.0),
}
