"""Particle packing by fictitious damped dynamics   [docs/physics.md §8; Colagrossi et al. 2012]."""

from ._jit import physics


def packing_damping(zeta, dt):
    """1 / (1 + zeta dt): the factor of the implicitly damped kick of :func:`packing_kick_i`."""
    return 1.0 / (1.0 + zeta * dt)


@physics
def packing_kick_i(u_a, grad_gamma_a, dt, beta, damping):
    """One component of the damped kick of du_i/dt = -beta grad Gamma_i - zeta u_i
    [docs/physics.md §8], with the damping taken implicitly:

        u_i <- (u_i - dt beta grad Gamma_i) / (1 + zeta dt),   damping = 1 / (1 + zeta dt).

    beta = 2 p0/rho0 makes -beta grad Gamma_i the SPH pressure gradient of a uniform pressure p0
    (which pushes particles away from crowded neighbours until Gamma is uniform); zeta ~ c_p/h
    damps the grid-scale mode close to critically.  Units: m/s."""
    return (u_a - dt * beta * grad_gamma_a) * damping
