"""The force of the fluid on wall bodies (lesph.forces): the reaction of the walls' pair terms
on the fluid, to round-off, for every scheme, and the columns a case gets."""

import numpy as np
import pytest

from lesph.case import Block, Circle, force_columns
from lesph.forces import wall_forces
from lesph.particles import FLUID
from lesph.runconfig import resolve
from lesph.simulation import Simulation

# ql_delta_les has the most pair terms (pressure, viscous, eddy, shifting); the others under -m
# slow (CI time)
SCHEMES = ["ql_delta_les"] + [pytest.param(s, marks=pytest.mark.slow)
                              for s in ("delta_sph", "delta_les", "sps")]


@pytest.mark.parametrize("scheme", SCHEMES)
def test_force_on_the_walls_is_minus_the_walls_force_on_the_fluid(scheme):
    """Poiseuille after 20 steps (fluid in motion, walls extrapolated): the force on all wall
    particles F_W = sum_w m_w a_w plus the fluid's sum_f m_f a_f (the pair terms alone, without
    the body force) vanishes to round-off (the pair terms are antisymmetric), for the whole
    right-hand side and for its pressure term alone; F_W is not small: it is 1e-3 of the
    body force on the fluid by then and grows to all of it in the steady state."""
    sim = Simulation(resolve({"case": "poiseuille", "scheme": scheme,
                              "poiseuille": {"H_dx": 10}, "numerics": {"threads": 1}}))
    sim.initialise()
    for _ in range(20):
        sim.step()
    sim.valid_table()
    walls = ~Block((-1e9, 0.0), (1e9, sim.case_params["H"]))
    st = sim.state
    fluid = st.kind == FLUID
    for part in ("total", "pressure"):
        F = np.array(wall_forces(sim, [("force", walls, a, part) for a in range(2)]))
        ma = sim.scheme.last["acc"] * st.m
        on_fluid = ma[:, fluid].sum(axis=1)
        scale = np.abs(ma[:, fluid]).sum()
        np.testing.assert_allclose(F + on_fluid, 0.0, atol=1e-12 * scale)
        if part == "total":
            body = st.m[fluid].sum() * sim.case_params["F"]
            assert F[0] > 1e-4 * body
    with pytest.raises(ValueError, match="a 3D region in a 2D case"):
        force_columns("w", Block((0, 0, 0), (1, 1, 1)), 2)
    assert list(force_columns("cyl", Circle((0, 0), 1.0), 2)) == [
        "cyl_Fx", "cyl_Fy", "cyl_Fpx", "cyl_Fpy"]


def test_moment_on_the_walls_is_minus_the_walls_moment_on_the_fluid_for_central_forces():
    """examples/taylor_couette.py (gap/dx = 8) after 4 steps with delta_sph (no shifting: its
    momentum term is not central either): with the Monaghan-Gingold viscous operator (pair forces along x_ij) the moment of all wall particles
    about a point plus the fluid's sum_f (x_f - c) x m_f a_f vanishes to round-off; with
    Morris's (along u_ij) it does not (docs/physics.md §11.7); the columns a case gets."""
    from pathlib import Path

    from lesph.cases import load_file

    load_file(Path(__file__).resolve().parents[1] / "examples" / "taylor_couette.py")
    c = (0.3, -0.2)
    walls = ~Block((-1.0, -1.0), (1.0, 1.0)) | Circle((0.0, 0.0), 1.0)
    residual = {}
    for op in ("monaghan_gingold", "morris"):
        sim = Simulation(resolve({"case": "taylor_couette",
                                  "delta_sph": {"viscous_operator": op, "shifting": False},
                                  "taylor_couette": {"gap_dx": 8}, "numerics": {"threads": 1}}))
        sim.initialise()
        for _ in range(4):
            sim.step()
        sim.valid_table()
        cols = force_columns("w", ~Circle((0.0, 0.0), 2.0) | Circle((0.0, 0.0), 1.0), 2,
                             centre=c)
        M, = wall_forces(sim, [cols["w_Mz"]])
        st = sim.state
        fluid = st.kind == FLUID
        ma = sim.scheme.last["acc"] * st.m
        r = st.x - np.array(c)[:, None]
        on_fluid = (r[0] * ma[1] - r[1] * ma[0])[fluid]
        residual[op] = abs(M + on_fluid.sum()) / abs(M)
        assert abs(M) > 1e-3 * np.abs(on_fluid).sum()
    assert residual["monaghan_gingold"] < 1e-12
    assert residual["morris"] > 1e-2
    assert list(force_columns("cyl", Circle((0, 0), 1.0), 2, centre=(0, 0))) == [
        "cyl_Fx", "cyl_Fy", "cyl_Fpx", "cyl_Fpy", "cyl_Mz", "cyl_Mpz"]
    assert len(force_columns("b", Block((0, 0, 0), (1, 1, 1)), 3, centre=(0, 0, 0))) == 12
    with pytest.raises(ValueError, match="centre must be 2 finite numbers"):
        force_columns("w", walls, 2, centre=(0, 0, 0))
