"""2D freely decaying turbulence from the 8 x 8 Taylor-Green array on packed particles
[docs/physics.md §10.2; Headway §3].

u = U sin(k0 x) cos(k0 y), v = -U cos(k0 x) sin(k0 y), p = (rho0 U^2/4)[cos 2k0x + cos 2k0y],
rho = rho0 + p/c0^2, k0 = 8 pi / L, sampled at positions packed from a random start
(:mod:`lesph.packing`, cached per (L/dx, seed)); the residual disorder of the packing is the only
perturbation of the array and triggers the transition.  m_i = rho_i(0) L^2 / N.
Snapshots every 0.5 L/U land exactly on tU/L = 1, 2, 3, 5.  Default scheme ql_delta_les.
Expected cost: L/dx = 150 (22 500 particles), to tU/L = 5, about 2 800 steps: 7 min (ql_delta_les)
and 4 min (delta_les, sps) with 2 threads on an idle 2-core machine (benchmarks/README.md).
"""

from __future__ import annotations

from ..config import Param
from ..particles import Particles
from ..schemes.base import Setup
from . import taylor_green

NAME = "decaying_turbulence"
DOC = "8x8 Taylor-Green array on packed particles (2D decaying turbulence, Headway §3)"

# the physical parameters are the Taylor-Green case's (same meaning, bounds and checks); only
# the defaults of Re and L/dx and the meaning of the seed differ
PARAMS = {
    "Re": Param(float, 1e4, "Reynolds number U L / nu", lo=0.0, lo_open=True),
    "L_dx": Param(int, 150, "resolution L / dx (sqrt of the particle number)", lo=1, hi=20000),
    **{k: taylor_green.PARAMS[k] for k in ("L", "U", "rho0", "Ma", "allow_high_mach")},
    "seed": Param(int, 1, "random seed of the packing start", lo=0),
}

DEFAULTS = {
    "scheme": "ql_delta_les",
    "time": {"t_end": 5.0},
    "output": {"snapshot_every": 0.5, "checkpoint_every": 1.0, "series_every": 5},
}

CELLS = 8


def _tg(params: dict) -> dict:
    return {**params, "cells": CELLS, "start": "packed", "perturb": 0.0}


def check(params: dict, run: dict) -> None:
    taylor_green.check(_tg(params), run, name=NAME)


def setup(params: dict) -> Setup:
    return taylor_green.setup(_tg(params))


def particles(params: dict, setup: Setup) -> Particles:
    return taylor_green.particles(_tg(params), setup)


def probes(params: dict, setup: Setup) -> dict:
    """``E_TG``: the energy still in the array's modes; the transition to turbulence is its
    fall below E_K."""
    return taylor_green.probes(_tg(params), setup)
