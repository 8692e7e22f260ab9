"""delta-LES-SPH of Di Mascio et al. 2017 as reconstructed in spec §3.4.

Lagrangian (du = 0, dx/dt = u); continuity -rho_i sum_j u_ji . grad_i W_ij V_j plus the
second-order density diffusion sum_j delta_ij psi^MC_ij . grad_i W_ij V_j with the
Molteni-Colagrossi psi^MC = (rho_j - rho_i) x_ji / |x_ji|^2 (no gradient correction, seed's
convention without the factor 2) and delta_ij the harmonic mean of nu^delta = (C_delta ell)^2 ||D||;
momentum as in ql_delta_les without the du term (pressure + viscous/LES with alpha_ij = nu +
harmonic mean of nu^T).
"""

from .les_passes import LES_PARAMS, DeltaLESBase


class DeltaLES(DeltaLESBase):
    name = "delta_les"
    SHIFTING = False
    RENORMALISED_PSI = False
    PARAMS = dict(LES_PARAMS)
    TERMS = ("continuity", "diffusion", "pressure", "viscous", "turbulent")
