"""Circular Couette flow: the fluid between two concentric cylinders, the inner one rotating, a
case of one's own with a rotating wall body and curved walls, written with lesph's public case
API only.

    lesph run examples/taylor_couette.py                          # gap / dx = 20
    lesph run examples/taylor_couette.py --set taylor_couette.gap_dx=40
    lesph cases examples/taylor_couette.py                        # its parameters

The inner cylinder (radius R1, body 1) turns at Omega about its axis, the outer one (R2, body 0)
rests.  At Re = Omega R1 (R2 - R1) / nu below the Taylor instability the steady flow is

    u_theta(r) = A r + B / r,  A = -Omega R1^2 / (R2^2 - R1^2),  B = Omega R1^2 R2^2 / (R2^2 - R1^2),

with the pressure p(r) = rho [A^2 r^2 / 2 + 2 A B ln r - B^2 / (2 r^2)] + const that holds the
fluid on its circles, and the fluid exerts on the inner cylinder the torque (per unit length)
T = -4 pi mu B (Landau & Lifshitz, Fluid Mechanics, §18).  The run starts from that state; its
series has the torques on both cylinders (``inner_Mz``, ``outer_Mz``, from lesph's moment
probes) and the velocity along a radius (``line<k>_u<x>``).  It ends with the torque's error
against T and the largest deviation of u_theta along the line, relative to Omega R1.
validation/taylor_couette/ runs three resolutions and gives the order.
"""

import math

import numpy as np

from lesph.case import (Box, Case, Circle, ConfigError, Motion, Param, Particles, Setup, WALL, Block, fill,
                        force_columns, kernel_radius, points_on_line, smoothing_length,
                        velocity_columns, wall_layers)

LINE = 9            # velocity probes along the radius y = 0, R1 < x < R2


def coefficients(p):
    """(A, B) of u_theta = A r + B / r (1/s, m^2/s)."""
    R1, R2, W = p["R1"], p["R2"], p["Omega"]
    return -W * R1 ** 2 / (R2 ** 2 - R1 ** 2), W * R1 ** 2 * R2 ** 2 / (R2 ** 2 - R1 ** 2)


def exact_velocity(p, x):
    """u(x) of the steady flow at points x (2, n), m/s."""
    A, B = coefficients(p)
    r2 = x[0] ** 2 + x[1] ** 2
    w = A + B / r2                    # u_theta / r
    return np.stack([-w * x[1], w * x[0]])


def exact_pressure(p, x):
    """p(x) of the steady flow, zero at the inner cylinder (Pa)."""
    A, B = coefficients(p)
    def f(r):
        return A * A * r * r / 2 + 2 * A * B * np.log(r) - B * B / (2 * r * r)
    return p["rho0"] * (f(np.hypot(x[0], x[1])) - f(p["R1"]))


def torque(p):
    """T = -4 pi mu B, the fluid's torque on the inner cylinder per unit length (N m/m)."""
    return -4.0 * math.pi * p["rho0"] * p["nu"] * coefficients(p)[1]


def geometry(p):
    dx = (p["R2"] - p["R1"]) / p["gap_dx"]
    # the walls a kernel radius thick and a row more: on a lattice a curved wall's deepest
    # row is ragged
    t = kernel_radius(smoothing_length(dx)) + dx
    S = p["R2"] + t
    return {"dx": dx, "t": t, "within": Block((-S, -S), (S, S)),
            "inner": Circle((0.0, 0.0), p["R1"]), "outer": Circle((0.0, 0.0), p["R2"])}


def setup(p):
    g = geometry(p)
    U = p["Omega"] * p["R1"]
    w = g["within"]
    return Setup(dim=2, box=Box(w.lo, w.hi, (False, False)), dx=g["dx"],
                 h=smoothing_length(g["dx"]), rho0=p["rho0"], c0=U / p["Ma"],
                 nu=U * (p["R2"] - p["R1"]) / p["Re"], U=U, walls=True, g=(0.0, 0.0))


def particles(p, s):
    """Fluid on the lattice of the annulus in the steady state (velocity and, through the
    equation of state, density); the inner disc's wall particles (body 1) and the outer ring's,
    a kernel radius and a row thick, with their radial normals."""
    g = geometry(p)
    q = dict(p, nu=s.nu)
    annulus = g["outer"] - g["inner"]
    xf = fill(annulus, s.dx, g["within"])
    xw, N = wall_layers(g["inner"] | ~g["outer"], s.dx, g["within"], g["t"])
    nf, nw = xf.shape[1], xw.shape[1]
    x = np.hstack([xf, xw])
    u = np.zeros_like(x)
    u[:, :nf] = exact_velocity(q, xf)
    rho = np.full(nf + nw, s.rho0)
    rho[:nf] += exact_pressure(q, xf) / s.c0 ** 2
    inner = np.hypot(xw[0], xw[1]) < p["R1"]
    body = np.r_[np.zeros(nf, np.int64), np.where(inner, 1, 0)]
    kind = np.r_[np.zeros(nf, np.int64), np.full(nw, WALL, np.int64)]
    return Particles(x, u, rho, np.full(nf + nw, s.rho0 * s.dx ** 2), np.arange(nf + nw), kind,
                     np.hstack([np.zeros((4, nf)), N]), body)


def motion(p, s):
    """Body 1 turns at Omega about the origin."""
    W = p["Omega"]
    return {1: Motion(angle=lambda t: W * t, angular_velocity=lambda t: W,
                      angular_acceleration=lambda t: 0.0, centre=(0.0, 0.0))}


def probes(p, s):
    """The torques about the axis on the inner cylinder's wall particles (inside R1) and on the
    outer ring's (outside R2), and the velocity at LINE points along the radius y = 0."""
    g = geometry(p)
    big = g["within"]
    cols = force_columns("inner", g["inner"], 2, centre=(0.0, 0.0))
    cols |= force_columns("outer", big - g["outer"], 2, centre=(0.0, 0.0))
    dr = (p["R2"] - p["R1"]) / (LINE + 1)
    pts = points_on_line((p["R1"] + dr, 0.0), (p["R2"] - dr, 0.0), LINE)
    return cols | velocity_columns("line", pts, 2)


def errors(p, s, series) -> dict:
    """The last row's torque error (T_inner / T - 1) and the largest |u_y - u_theta(x)| / (Omega
    R1) along the line (the line is y = 0: u_y is u_theta there)."""
    q = dict(p, nu=s.nu)
    dr = (p["R2"] - p["R1"]) / (LINE + 1)
    r = p["R1"] + dr * np.arange(1, LINE + 1)
    u = np.array([series[f"line{k}_uy"][-1] for k in range(LINE)])
    A, B = coefficients(q)
    return {"torque": series["inner_Mz"][-1] / torque(q) - 1.0,
            "u_line": float(np.max(np.abs(u - (A * r + B / r)))) / (p["Omega"] * p["R1"])}


def verdict(p, s, series):
    e = errors(p, s, series)
    return (f"torque on the inner cylinder {100 * e['torque']:+.2f} % of -4 pi mu B; "
            f"max |u_theta - exact| / (Omega R1) along a radius {e['u_line']:.2e}")


def check(p, run):
    if not p["R2"] > p["R1"]:
        raise ConfigError(f"taylor_couette.R2 ({p['R2']}) must exceed R1 ({p['R1']})")


case = Case(
    "taylor_couette", setup=setup, particles=particles, motion=motion, probes=probes,
    verdict=verdict,
    doc="Circular Couette flow between concentric cylinders, the inner one rotating",
    params={
        "gap_dx": Param(int, 20, "gap R2 - R1 over dx", lo=8, hi=2000),
        "R1": Param(float, 1.0, "inner radius (m)", lo=0.0, lo_open=True),
        "R2": Param(float, 2.0, "outer radius (m)", lo=0.0, lo_open=True),
        "Omega": Param(float, 1.0, "inner cylinder's angular velocity (rad/s)", lo=0.0,
                       lo_open=True),
        "Re": Param(float, 5.0, "Omega R1 (R2 - R1) / nu", lo=0.0, lo_open=True, hi=50.0),
        "rho0": Param(float, 1.0, "density (kg/m^3)", lo=0.0, lo_open=True),
        "Ma": Param(float, 0.1, "Mach number Omega R1 / c0", lo=0.0, lo_open=True, hi=0.1),
    },
    check=check,
    # particle shifting: without it the particles of the shear flow pair up (their nearest
    # distance fell to 0.2 dx by t = 2 at gap/dx = 24) and the budget breaks
    defaults={"scheme": "delta_sph", "delta_sph": {"viscous_operator": "monaghan_gingold",
                                                   "shifting": True},
              "time": {"t_end": 3.0}, "output": {"snapshot_every": 0.25,
                                                  "checkpoint_every": 1.0}})
