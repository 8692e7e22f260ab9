"""A decaying shear wave: a case of one's own, written with lesph's public case API only.

    lesph run examples/shear_wave.py                       # 64 x 64 particles, to tU/L = 1
    lesph run examples/shear_wave.py --set shear_wave.L_dx=128 --set shear_wave.Re=200
    lesph cases examples/shear_wave.py                     # its parameters

In a bi-periodic square of side L the shear wave u = U sin(k y), v = 0 (k = 2 pi / L) is an
exact solution of the incompressible Navier-Stokes equations: the nonlinear term vanishes, the
pressure is uniform, and the wave decays as U exp(-nu k^2 t).  The run ends with the error of
max|u| against that decay.  docs/cases.md ("Your own case") builds this file step by step.
"""

import math

import numpy as np

from lesph.case import Box, Case, Param, Particles, Setup, lattice, smoothing_length


def setup(p):
    """The run's constants: a periodic box, dx from the resolution, c0 = U / Ma."""
    L, U = p["L"], p["U"]
    dx = L / p["L_dx"]
    return Setup(dim=2, box=Box((0.0, 0.0), (L, L), (True, True)), dx=dx,
                 h=smoothing_length(dx), rho0=p["rho0"], c0=U / p["Ma"],
                 nu=U * L / p["Re"], U=U)


def particles(p, s):
    """A lattice of spacing dx carrying the wave; uniform density, m = rho0 dx^2."""
    x = lattice(s.box.lo, s.box.hi, s.dx)
    n = x.shape[1]
    k = 2.0 * math.pi / p["L"]
    u = np.vstack([p["U"] * np.sin(k * x[1]), np.zeros(n)])
    rho = np.full(n, s.rho0)
    return Particles(x, u, rho, rho * s.dx ** 2, np.arange(n))


def verdict(p, s, series):
    """The closing line: max|u| against U exp(-nu k^2 t), at the end and at its worst."""
    k = 2.0 * math.pi / p["L"]
    t = np.asarray(series["t"], float)
    err = np.asarray(series["u_max"], float) / (p["U"] * np.exp(-s.nu * k * k * t)) - 1.0
    w = int(np.argmax(np.abs(err)))
    return (f"max|u| against the exact decay U exp(-nu k^2 t): {100 * err[-1]:+.2f}% at "
            f"tU/L = {t[-1] * p['U'] / p['L']:.3g}; largest {100 * err[w]:+.2f}% at "
            f"{t[w] * p['U'] / p['L']:.3g}")


case = Case(
    "shear_wave", setup=setup, particles=particles, verdict=verdict,
    doc="a decaying shear wave u = U sin(2 pi y / L) in a periodic square (exact decay)",
    params={
        "L_dx": Param(int, 64, "particles per side L / dx", lo=16, hi=4096),
        "Re": Param(float, 100.0, "Reynolds number U L / nu", lo=0.0, lo_open=True),
        "L": Param(float, 1.0, "box side L (m)", lo=0.0, lo_open=True),
        "U": Param(float, 1.0, "wave amplitude U (m/s)", lo=0.0, lo_open=True),
        "rho0": Param(float, 1.0, "density (kg/m^3)", lo=0.0, lo_open=True),
        "Ma": Param(float, 0.1, "Mach number U / c0", lo=0.0, lo_open=True, hi=0.1),
    },
    defaults={"scheme": "delta_sph", "time": {"t_end": 1.0},
              "output": {"snapshot_every": 0.25, "checkpoint_every": 0.5}})
