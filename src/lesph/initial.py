"""Initial states from Python functions, for a case's ``particles(p, s)``: the fluid's
velocity, pressure or density as functions of the positions, and the hydrostatic pressure
under a free surface.

    from lesph.case import fluid_state, hydrostatic_pressure
    xf = fill(water, s.dx, within)
    u, rho, m = fluid_state(xf, s, velocity=lambda x: np.stack([np.sin(x[1]), 0 * x[0]]),
                            pressure=lambda x: hydrostatic_pressure(x, s, surface=0.5))

Pressure becomes density through the linear equation of state, rho = rho0 + p / c0^2
(:func:`lesph.physics.eos.density_linear_i`), and masses are rho dx^DIM (a lattice's
volumes).  Functions take positions (DIM, n) and return (DIM, n) velocities or (n,) scalars
(SI units); a wrong shape or a non-finite value is one line naming the function.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .config import ConfigError
from .physics.eos import density_linear_i


def _field(what: str, f: Callable, x: np.ndarray, shape: tuple,
           where: str = "fluid_state") -> np.ndarray:
    try:
        v = np.asarray(f(x), dtype=np.float64)
    except ConfigError:
        raise
    except Exception as e:                  # the case's own function
        raise ConfigError(f"{where}: {what}(x) raised {type(e).__name__}: {e}") from None
    if v.ndim == 0:                         # one number for every point
        v = np.full(shape, float(v))
    if v.shape != shape:
        raise ConfigError(f"{where}: {what}(x) gave shape {v.shape} for {x.shape[1]} points, "
                          f"expected {shape}")
    if not np.isfinite(v).all():
        raise ConfigError(f"{where}: {what}(x) is not finite at "
                          f"{int((~np.isfinite(v)).sum())} values")
    return v


def fluid_state(x, setup, velocity: Callable | None = None, pressure: Callable | None = None,
                density: Callable | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(u (DIM, n), rho (n,), m (n,)) of fluid particles at x (DIM, n): u = velocity(x) (zero
    without), rho = density(x), or rho0 + pressure(x) / c0^2, or rho0; m = rho dx^DIM."""
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] != setup.dim:
        raise ConfigError(f"fluid_state: positions must be ({setup.dim}, n), got {x.shape}")
    if pressure is not None and density is not None:
        raise ConfigError("fluid_state: give the pressure or the density, not both")
    n = x.shape[1]
    u = (_field("velocity", velocity, x, (setup.dim, n)) if velocity is not None
         else np.zeros_like(x))
    if density is not None:
        rho = _field("density", density, x, (n,))
        if not (rho > 0).all():
            raise ConfigError("fluid_state: density(x) must be positive")
    elif pressure is not None:
        rho = density_linear_i(_field("pressure", pressure, x, (n,)), setup.rho0, setup.c0)
    else:
        rho = np.full(n, setup.rho0)
    return u, rho, rho * setup.dx ** setup.dim


def hydrostatic_pressure(x, setup, surface) -> np.ndarray:
    """p = rho0 |g| (eta - z) at x (DIM, n) under a free surface at height eta (m) along the
    axis opposite to gravity: ``surface`` a number, or a function of the positions giving eta
    at each one's horizontal place (n,).  Gravity is the setup's g, which must lie along one
    axis.  Pa; negative above the surface."""
    x = np.asarray(x, dtype=np.float64)
    g = np.asarray(setup.body_force, dtype=np.float64)
    axes = np.flatnonzero(g)
    if len(axes) != 1:
        raise ConfigError(f"hydrostatic_pressure: gravity must lie along one axis, got g = "
                          f"{tuple(g)}")
    a = int(axes[0])
    up = -np.sign(g[a])                         # the direction opposite to gravity
    eta = _field("surface", surface, x, (x.shape[1],), "hydrostatic_pressure") \
        if callable(surface) else \
        np.full(x.shape[1], float(surface))
    return setup.rho0 * abs(g[a]) * up * (eta - x[a])
