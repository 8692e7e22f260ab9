"""Equation of state and the compressible (elastic) energy it implies."""

import math

from ._jit import physics


@physics
def pressure_linear_i(rho_i, rho0, c0):
    """Linear equation of state  p_i = c0^2 (rho_i - rho0)   [Headway eq. 18; spec §2.2].

    Units: Pa (kg m^-1 s^-2) for rho in kg m^-3 and c0 in m/s.
    """
    return c0 * c0 * (rho_i - rho0)


@physics
def compressible_energy_i(rho_i, rho0, c0):
    """Specific compressible energy of the linear EOS   [spec §9.1]

        e(rho) = int_{rho0}^{rho} p(s)/s^2 ds = c0^2 [ ln(rho/rho0) + rho0/rho - 1 ],

    so that d(m e)/dt = V (p/rho) drho/dt.  Units: J/kg.
    """
    return c0 * c0 * (math.log(rho_i / rho0) + rho0 / rho_i - 1.0)
