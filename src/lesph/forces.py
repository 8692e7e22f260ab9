"""The force of the fluid on a wall body   [docs/physics.md §11.7].

Every pass of a scheme runs over wall particles too (:mod:`lesph.schemes.walls`), so the
momentum pass leaves on each wall particle w the acceleration a_w its fluid and wall neighbours
would give it, from the same pair terms and the wall state of that right-hand side.  The
pair terms of the pressure, viscous, eddy-viscous and shifting-momentum parts are
antisymmetric (m_i a_ij = -m_j a_ji: each is V_i V_j times a symmetric factor times grad_i W_ij),
so the force of the fluid on the wall particles of a body B is

    F_B = sum_{w in B} m_w a_w = -sum_{w in B} sum_f m_f a_{f<-w}     (N; N/m in 2D)

the reaction of what the body does to the fluid; the pairs of wall particles inside B cancel.
Pairs between B and another wall body within a kernel radius of it do not: keep bodies at
least R = 4 dx apart for F_B to be the fluid's alone.  ``divergence_correction`` of
``ql_delta_les`` is not antisymmetric (it is off by default).

F_B^p, the pressure part, is the same sum over a right-hand side of the pressure term alone;
F_B - F_B^p is the viscous part (with the eddy viscosity and the shifting terms of the
δ-LES schemes).  Both come from one extra right-hand side each, at the times of the series.
The moment about a point c is M_B = sum_{w in B} (x_w - c) x m_w a_w (N m; N m/m in 2D, its
z component), and its pressure part likewise.
"""

from __future__ import annotations

import numpy as np

from .particles import WALL

PARTS = ("total", "pressure")


def force_columns(name: str, region, dim: int, centre=None) -> dict:
    """Series columns for the force on the wall particles inside ``region`` (a
    :class:`lesph.geometry.Region` that contains the body's wall particles and no other's):
    ``<name>_F<x>`` the total and ``<name>_Fp<x>`` its pressure part, per axis, as
    ``Case.probes`` returns them; with ``centre`` (DIM numbers, m, a point fixed in space) also
    the moment about it, ``<name>_M<z>`` and ``<name>_Mp<z>`` (z only in 2D)."""
    if not name.isidentifier():
        raise ValueError(f"force probe name {name!r} must be an identifier")
    if region.dim != dim:
        raise ValueError(f"force probe {name!r}: a {region.dim}D region in a {dim}D case")
    cols = {}
    for part, tag in (("total", "F"), ("pressure", "Fp")):
        for a in range(dim):
            cols[f"{name}_{tag}{'xyz'[a]}"] = ("force", region, a, part)
    if centre is not None:
        c = np.asarray(centre, dtype=np.float64).reshape(-1)
        if c.shape != (dim,) or not np.isfinite(c).all():
            raise ValueError(f"force probe {name!r}: centre must be {dim} finite numbers, got "
                             f"{centre!r}")
        for part, tag in (("total", "M"), ("pressure", "Mp")):
            for a in ((2,) if dim == 2 else range(3)):
                cols[f"{name}_{tag}{'xyz'[a]}"] = ("moment", region, a, part, tuple(c))
    return cols


def moment(r: np.ndarray, F: np.ndarray, axis: int) -> np.ndarray:
    """Component ``axis`` of r x F per particle, r and F (DIM, n); in 2D the z component
    r_x F_y - r_y F_x (axis 2)."""
    a, b = (axis + 1) % 3, (axis + 2) % 3
    return r[a] * F[b] - r[b] * F[a]


def wall_forces(sim, specs) -> list[float]:
    """The value of each ("force", region, axis, part) or ("moment", region, axis, part,
    centre) spec in the current state of ``sim`` (its neighbour table valid), from at most two
    right-hand sides."""
    scheme, st, be = sim.scheme, sim.state, sim.backend
    parts = sorted({s[3] for s in specs}, key=PARTS.index)
    x = be.to_host(st.x)
    wall = be.to_host(st.kind) == WALL
    own = np.zeros(x.shape[1], dtype=bool)
    own[:sim.halo.owned(x.shape[1])] = True
    m = be.to_host(st.m)
    masks = {}
    for s in specs:
        if id(s[1]) not in masks:
            masks[id(s[1])] = wall & own & s[1].contains(x)
    values = {}
    for part in parts:
        terms = None if part == "total" else ("pressure",)
        scheme.rhs(st.x, st.u, st.rho, st.m, sim.nlist, terms=terms, kind=st.kind, N=st.N,
                   body=st.body)
        ma = be.to_host(scheme.last["acc"]) * m
        for s in specs:
            mask = masks[id(s[1])]
            if s[0] == "force":
                key, f = (id(s[1]), part, "force"), ma
            else:
                key = (id(s[1]), part, "moment", s[2], s[4])
                f = moment(x - np.asarray(s[4]).reshape(-1, 1), ma, s[2])[None, :]
            if s[3] == part and key not in values:
                values[key] = sim.halo.sum(be.to_device(np.where(mask, f, 0.0)), axis=1)
    # the next right-hand side is the step's: it restores the scheme's own terms
    return [float(values[(id(s[1]), s[3], "force")][s[2]]) if s[0] == "force" else
            float(values[(id(s[1]), s[3], "moment", s[2], s[4])][0]) for s in specs]
