"""The subgrid models on laminar Taylor-Green starts: nu^T / nu at t = 0 (max and mean over the
particles), from one right-hand side of each model (docs/physics.md §2.6).

    python validation/sgs/laminar.py            # writes validation/sgs/laminar.md

2D: the seed's 8 x 8 array at Re = U L / nu = 1e4 (decaying_turbulence's laminar start) on a
lattice, L/dx = 64.  3D: the Taylor-Green vortex at Re = 1600 in the standard units
(box 2 pi L_0, Re = U L_0 / nu, so U (box side) / nu = 1600 * 2 pi), L/dx = 64 particles per
box side.  The scheme is ql_delta_les with its defaults (C_S = 0.12, ell = R = 4 dx).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from lesph.runconfig import resolve
from lesph.schemes.les import SGS_KAPPA2, SGS_MODELS
from lesph.simulation import Simulation

HERE = Path(__file__).resolve().parent
CASES = {
    "2D, 8 x 8 array, Re 1e4, L/dx 64": {"case": "taylor_green", "taylor_green": {
        "cells": 8, "Re": 1e4, "L_dx": 64, "start": "lattice"}},
    "3D TGV, Re 1600, 64^3": {"case": "taylor_green_3d", "taylor_green_3d": {
        "cells": 2, "Re": 1600 * 2 * math.pi, "L_dx": 64}},
}


def ratio(raw: dict, model: str) -> tuple[float, float]:
    raw = {**raw, "scheme": "ql_delta_les", "ql_delta_les": {"sgs_model": model},
           "numerics": {"threads": 0}}
    sim = Simulation(resolve(raw))
    sim.initialise()
    sim.scheme.rhs(sim.state.x, sim.state.u, sim.state.rho, sim.state.m, sim.nlist)
    nu_t = np.asarray(sim.backend.to_host(sim.scheme.last["nu_t"]))
    return float(nu_t.max() / sim.setup.nu), float(nu_t.mean() / sim.setup.nu)


def main() -> int:
    import warnings
    warnings.simplefilter("ignore")       # L/dx 64 is coarse for the 8 x 8 array: on purpose
    rows = []
    for label, raw in CASES.items():
        for model in SGS_MODELS:
            mx, mean = ratio(raw, model)
            rows.append(f"| {label} | {model} | {SGS_KAPPA2[model]:g} | {mx:.3g} | {mean:.3g} |")
            print(rows[-1], flush=True)
    text = "\n".join([
        "# Subgrid models on laminar starts: nu^T / nu at t = 0", "",
        "Made by `python validation/sgs/laminar.py` (one right-hand side per row; "
        "ql_delta_les, C_S = 0.12, ell = R = 4 dx, kappa_m^2 from lesph.schemes.les.SGS_KAPPA2).",
        "", "| start | model | kappa_m^2 | max nu^T/nu | mean nu^T/nu |", "|---|---|---|---|---|",
        *rows, ""])
    (HERE / "laminar.md").write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
