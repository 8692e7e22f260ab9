"""The public case API: a flow of one's own as a Python file, ``lesph run my_flow.py``
[docs/cases.md, "Your own case"].

A case file defines one :class:`Case`::

    from lesph.case import Case, Param, Setup, Box, Particles, lattice, smoothing_length

    def setup(p):
        dx = p["L"] / p["L_dx"]
        return Setup(dim=2, box=Box((0, 0), (p["L"], p["L"]), (True, True)), dx=dx,
                     h=smoothing_length(dx), rho0=1.0, c0=10 * p["U"], nu=p["U"] * p["L"] / p["Re"],
                     U=p["U"])

    def particles(p, s):
        x = lattice(s.box.lo, s.box.hi, s.dx)
        ...
        return Particles(x, u, rho, m, np.arange(x.shape[1]))

    case = Case("my_flow", setup=setup, particles=particles, doc="...",
                params={"L_dx": Param(int, 64, "particles per side", lo=16), ...})

Its parameters are set like a built-in case's (``--set my_flow.L_dx=128``, a ``[my_flow]``
section), checked by the same :class:`Param` machinery, listed by ``lesph cases my_flow.py``.
The run directory keeps a copy of the file (``RUN/case/``, with its SHA-256), so
``lesph run --restart RUN``, ``--init-from RUN`` and ``lesph report RUN`` need no original.
Installed packages register cases under the entry-point group ``lesph.cases`` (each entry a
:class:`Case` or a module with NAME, DOC, PARAMS, setup and particles).

Units are SI throughout; positions are ``(DIM, n)`` arrays.
"""

from __future__ import annotations

import keyword
from typing import Callable

import numpy as np

from .config import ConfigError, Param
from .domain import Box
from .forces import force_columns
from .geometry import (SDF, Ball, Block, Circle, Cylinder, Polygon, Predicate, Region, Sphere,
                       fill, lattice, lattice_in, projector, wall_layers)
from .initial import fluid_state, hydrostatic_pressure
from .kernels import kernel_radius, smoothing_length
from .mesh import Mesh
from .motion import Motion
from .particle_file import nearest_distances, read_particles
from .particles import FLUID, WALL, Particles
from .probes import points_on_line, velocity_columns
from .schemes.base import Setup

__all__ = ["Ball", "Block", "Box", "Case", "Circle", "ConfigError", "Cylinder", "FLUID", "Mesh",
           "Motion",
           "Param",
           "Particles", "Polygon", "Predicate", "Region", "SDF", "Setup", "Sphere", "WALL",
           "fill", "fluid_state", "force_columns", "hydrostatic_pressure", "kernel_radius",
           "lattice", "lattice_in", "points_on_line",
           "projector", "read_particles", "smoothing_length", "velocity_columns", "wall_layers"]


class Case:
    """A flow: its name, parameters and the two functions that build it.

    ``name``: the case's name (an identifier; its ``[name]`` section holds its parameters);
    ``setup(params) -> Setup``: the constants of the run (dimension, box, dx, h, rho0, c0, nu,
    U, walls, gravity); ``particles(params, setup) -> Particles``: the initial particles;
    ``params``: name -> :class:`Param`; ``doc``: one line for ``lesph cases``;
    ``defaults``: settings of other sections the case changes unless given (e.g.
    ``{"scheme": "delta_sph", "time": {"t_end": 2.0}}``); ``check(params, run)``: cross-checks
    that raise :class:`ConfigError` (``run``: all resolved parameters); ``probes(params, setup)``:
    extra series columns (docs/physics.md §9.4, §11.6, §11.7); ``verdict(params, setup,
    series)``: the closing line of ``lesph run``; ``motion(params, setup)``: the moving wall
    bodies, {body number: :class:`Motion`} (docs/physics.md §11.8).
    """

    def __init__(self, name: str, setup: Callable, particles: Callable,
                 params: dict | None = None, doc: str = "", defaults: dict | None = None,
                 check: Callable | None = None, probes: Callable | None = None,
                 verdict: Callable | None = None, motion: Callable | None = None):
        if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
            raise ConfigError(f"Case name {name!r} must be an identifier (letters, digits, _)")
        for what, f in (("setup", setup), ("particles", particles), ("check", check),
                        ("probes", probes), ("verdict", verdict), ("motion", motion)):
            if f is not None and not callable(f):
                raise ConfigError(f"Case {name!r}: {what} must be a function, got {f!r}")
        params = dict(params or {})
        for k, p in params.items():
            if not isinstance(p, Param):
                raise ConfigError(f"Case {name!r}: parameter {k!r} must be a Param, got {p!r}")
        self.NAME, self.DOC, self.PARAMS = name, doc or name, params
        self.DEFAULTS = dict(defaults or {})
        self._setup, self._particles, self._check = setup, particles, check
        if probes is not None:
            self.probes = probes
        if verdict is not None:
            self.verdict = verdict
        if motion is not None:
            self.motion = motion
        self.source = None            # (path, sha256) of the file it was loaded from
        self.__doc__ = doc

    def setup(self, params: dict) -> Setup:
        s = self._setup(params)
        if not isinstance(s, Setup):
            raise ConfigError(f"case {self.NAME!r}: setup() must return a Setup, got "
                              f"{type(s).__name__}")
        return s

    def particles(self, params: dict, setup: Setup) -> Particles:
        p = self._particles(params, setup)
        if not isinstance(p, Particles):
            raise ConfigError(f"case {self.NAME!r}: particles() must return Particles, got "
                              f"{type(p).__name__}")
        if p.x.shape[0] != setup.dim:
            raise ConfigError(f"case {self.NAME!r}: particles() gave {p.x.shape[0]}D positions "
                              f"for a {setup.dim}D setup")
        if not np.isfinite(p.x).all() or not np.isfinite(p.u).all():
            raise ConfigError(f"case {self.NAME!r}: particles() gave non-finite positions or "
                              f"velocities")
        check_walls(f"case {self.NAME!r}", p, setup)
        return p

    def check(self, params: dict, run: dict) -> None:
        if self._check is not None:
            self._check(params, run)

    def __repr__(self) -> str:
        return f"Case({self.NAME!r})"


def check_walls(what: str, p: Particles, setup: Setup) -> None:
    """The wall particles of ``p`` fit ``setup``: walls only with ``setup.walls``; every wall
    particle with a normal projector (N != 0); no fluid particle inside a wall (closer than
    dx/2 to a wall particle); walls at least one kernel radius R thick behind every face that
    fluid touches: along the normal of each wall particle within 1.5 dx of the fluid, the point
    R - 3dx/4 below the wall surface (taken halfway to the nearest fluid particle) must be
    nearer to a wall particle than to fluid, and within 3dx/4 of one.  Raises
    :class:`ConfigError` naming ``what``."""
    wall = p.kind == WALL
    if (p.body[~wall] != 0).any() or (p.body < 0).any():
        raise ConfigError(f"{what}: body numbers are >= 1 on the wall particles of a moving "
                          f"body and 0 elsewhere (fluid particles have 0)")
    if not wall.any():
        return
    if not setup.walls:
        raise ConfigError(f"{what}: particles() gave {int(wall.sum())} wall particles but "
                          f"setup() has walls=False")
    d = setup.dim
    trace = p.N[::d + 1].sum(axis=0)
    bare = wall & (trace < 0.5)
    if bare.any():
        k = int(np.argmax(bare))
        raise ConfigError(f"{what}: {int(bare.sum())} wall particles have no wall normal (the "
                          f"first at x = {_at(p.x[:, k])}); build walls with "
                          f"lesph.geometry.wall_layers or give Particles(..., N=projector(n))")
    xf, xw = p.x[:, ~wall], p.x[:, wall]
    dist = nearest_distances(xf, setup.box, xw)
    inside = dist < 0.5 * setup.dx
    if inside.any():
        k = int(np.argmax(inside))
        raise ConfigError(f"{what}: {int(inside.sum())} fluid particles overlap a wall "
                          f"(closer than dx/2 to a wall particle; the first at x = "
                          f"{_at(xf[:, k])}): leave the solid out of the fluid region")
    # face particles (one normal, fluid within 1.5 dx): walls behind them R - dx deep
    Nw, tw = p.N[:, wall], trace[wall]
    d_fluid = nearest_distances(xw, setup.box, xf)
    face = (np.abs(tw - 1.0) < 1e-6) & (d_fluid < 1.5 * setup.dx)
    if not face.any():
        return
    M = Nw[:, face].reshape(d, d, -1)
    col = np.argmax(np.einsum("aak->ak", M), axis=0)
    n = M[:, col, np.arange(col.size)]
    n /= np.sqrt((n * n).sum(axis=0))
    xs = xw[:, face]
    # the side of the fluid: where a point dx along +n or -n is nearer to fluid
    plus = nearest_distances(xs + setup.dx * n, setup.box, xf)
    minus = nearest_distances(xs - setup.dx * n, setup.box, xf)
    s = np.where(plus < minus, 1.0, -1.0)
    depth = kernel_radius(setup.h) - 0.75 * setup.dx - 0.5 * d_fluid[face]
    q = xs - s * depth * n
    to_wall = nearest_distances(q, setup.box, xw)
    thin = (to_wall > 0.75 * setup.dx) | (nearest_distances(q, setup.box, xf) < to_wall)
    if thin.any():
        k = int(np.argmax(thin))
        raise ConfigError(f"{what}: a wall is thinner than the kernel radius R = "
                          f"{kernel_radius(setup.h):.4g} behind the face particle at x = "
                          f"{_at(xs[:, k])} ({int(thin.sum())} such): a fluid particle at the "
                          f"face would not have a full kernel support")


def _at(x) -> str:
    return "(" + ", ".join(f"{float(c):.4g}" for c in x) + ")"
