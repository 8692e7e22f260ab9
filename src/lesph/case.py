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
from .kernels import kernel_radius, smoothing_length
from .particle_file import read_particles
from .particles import FLUID, WALL, Particles
from .schemes.base import Setup

__all__ = ["Box", "Case", "ConfigError", "FLUID", "Param", "Particles", "Setup", "WALL",
           "kernel_radius", "lattice", "read_particles", "smoothing_length"]


class Case:
    """A flow: its name, parameters and the two functions that build it.

    ``name``: the case's name (an identifier; its ``[name]`` section holds its parameters);
    ``setup(params) -> Setup``: the constants of the run (dimension, box, dx, h, rho0, c0, nu,
    U, walls, gravity); ``particles(params, setup) -> Particles``: the initial particles;
    ``params``: name -> :class:`Param`; ``doc``: one line for ``lesph cases``;
    ``defaults``: settings of other sections the case changes unless given (e.g.
    ``{"scheme": "delta_sph", "time": {"t_end": 2.0}}``); ``check(params, run)``: cross-checks
    that raise :class:`ConfigError` (``run``: all resolved parameters); ``probes(params, setup)``:
    extra series columns (docs/physics.md §9.4, §11.6); ``verdict(params, setup, series)``: the
    closing line of ``lesph run``.
    """

    def __init__(self, name: str, setup: Callable, particles: Callable,
                 params: dict | None = None, doc: str = "", defaults: dict | None = None,
                 check: Callable | None = None, probes: Callable | None = None,
                 verdict: Callable | None = None):
        if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
            raise ConfigError(f"Case name {name!r} must be an identifier (letters, digits, _)")
        for what, f in (("setup", setup), ("particles", particles), ("check", check),
                        ("probes", probes), ("verdict", verdict)):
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
        return p

    def check(self, params: dict, run: dict) -> None:
        if self._check is not None:
            self._check(params, run)

    def __repr__(self) -> str:
        return f"Case({self.NAME!r})"


def lattice(lo, hi, dx: float) -> np.ndarray:
    """Cell-centred Cartesian lattice of spacing dx filling [lo, hi) (one point per cell of
    side dx whose centre lies inside), as (DIM, n) float64 in C order (the last axis fastest)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if lo.shape != hi.shape or lo.ndim != 1 or lo.size not in (2, 3):
        raise ConfigError(f"lattice: lo and hi must be 2 or 3 coordinates, got {lo} and {hi}")
    if not dx > 0:
        raise ConfigError(f"lattice: dx must be > 0, got {dx}")
    # a whole number of spacings up to round-off counts as whole (1 / 64 * 64 = 1)
    axes = [a + (np.arange(int(np.floor((b - a) / dx + 1e-9))) + 0.5) * dx
            for a, b in zip(lo, hi)]
    grids = np.meshgrid(*axes, indexing="ij")
    return np.ascontiguousarray(np.vstack([g.ravel() for g in grids]))
