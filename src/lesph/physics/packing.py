"""Particle packing by fictitious damped dynamics   [Colagrossi et al. 2012; spec §7]."""

from ._jit import physics


@physics
def packing_force_ij(V0):
    """Weight of grad_i W_ij in grad Gamma_i = sum_j grad_i W_ij V0, the gradient of the kernel
    sum Gamma_i = sum_j W_ij V0   [spec §7.1].  The packing acceleration is -beta grad Gamma_i
    - zeta u_i with beta = 2 p0/rho0: the SPH pressure gradient of a uniform pressure p0, which
    pushes particles away from crowded neighbours until Gamma is uniform."""
    return V0
