"""Equation of state and the compressible (elastic) energy it implies."""

import math

from ._jit import physics


@physics
def pressure_linear_i(rho_i, rho0, c0):
    """Linear equation of state  p_i = c0^2 (rho_i - rho0)   [docs/physics.md §6.1; Headway eq. 18].

    Units: Pa (kg m^-1 s^-2) for rho in kg m^-3 and c0 in m/s.
    """
    return c0 * c0 * (rho_i - rho0)


@physics
def particle_volume_i(m_i, rho_i):
    """V_i = m_i / rho_i: the volume of particle i (masses are constant)   [docs/physics.md §6.1].
    Units: m^3 (m^2 per unit depth in 2D)."""
    return m_i / rho_i


@physics
def compressible_energy_i(rho_i, rho0, c0):
    """Specific compressible energy of the linear EOS   [docs/physics.md §7]

        e(rho) = int_{rho0}^{rho} p(s)/s^2 ds = c0^2 [ ln(rho/rho0) + rho0/rho - 1 ],

    so that d(m e)/dt = V (p/rho) drho/dt.  Units: J/kg.
    """
    return c0 * c0 * (math.log(rho_i / rho0) + rho0 / rho_i - 1.0)


@physics
def density_linear_i(p_i, rho0, c0):
    """The inverse of the linear equation of state  rho_i = rho0 + p_i / c0^2   [docs/physics.md
    §6.1]: the density of a wall particle from its extrapolated pressure (§11.1).
    Units: kg m^-3."""
    return rho0 + p_i / (c0 * c0)
