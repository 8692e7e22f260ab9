"""lesph.initial: the fluid's state from functions (velocity, pressure through the EOS, or
density; masses rho dx^DIM), the hydrostatic pressure under a free surface (flat or a function
of the place, gravity along either sense of an axis), and one-line errors."""

import math

import numpy as np
import pytest

from lesph.case import Box, ConfigError, Setup, fluid_state, hydrostatic_pressure, lattice


def setup(g=(0.0, -9.81)):
    return Setup(dim=2, box=Box((0.0, 0.0), (1.0, 1.0), (False, False)), dx=0.05, h=0.1,
                 rho0=1000.0, c0=30.0, nu=1e-6, U=1.0, walls=True, g=g)


def test_fluid_state_from_functions():
    s = setup()
    x = lattice((0.0, 0.0), (1.0, 0.5), s.dx)
    u, rho, m = fluid_state(x, s, velocity=lambda x: np.stack([np.sin(x[1]), x[0] ** 2]),
                            pressure=lambda x: hydrostatic_pressure(x, s, surface=0.5))
    np.testing.assert_array_equal(u, np.stack([np.sin(x[1]), x[0] ** 2]))
    p = s.rho0 * 9.81 * (0.5 - x[1])
    np.testing.assert_allclose(rho, s.rho0 + p / s.c0 ** 2, rtol=1e-15)
    np.testing.assert_array_equal(m, rho * s.dx ** 2)
    u0, rho0, _ = fluid_state(x, s)
    assert (u0 == 0).all() and (rho0 == s.rho0).all()
    _, rho_d, _ = fluid_state(x, s, density=lambda x: 1000.0 + x[1])
    np.testing.assert_array_equal(rho_d, 1000.0 + x[1])


def test_hydrostatic_pressure_under_flat_and_tilted_surfaces():
    s = setup()
    x = np.array([[0.2, 0.2, 0.7], [0.0, 0.6, 0.1]])
    np.testing.assert_allclose(hydrostatic_pressure(x, s, 0.5),
                               1000.0 * 9.81 * np.array([0.5, -0.1, 0.4]), rtol=1e-15)
    eta = lambda x: 0.5 + 0.05 * np.cos(math.pi * x[0])        # noqa: E731
    np.testing.assert_allclose(hydrostatic_pressure(x, s, eta),
                               1000.0 * 9.81 * (eta(x) - x[1]), rtol=1e-15)
    # gravity along +x: the surface is the plane x = 0.3, the water at x < 0.3... reversed
    s2 = setup(g=(4.0, 0.0))
    np.testing.assert_allclose(hydrostatic_pressure(x, s2, 0.3),
                               1000.0 * 4.0 * (x[0] - 0.3), rtol=1e-15)


def test_the_sloshing_case_start_is_the_helpers():
    """validation/sloshing's tilted-surface start (its own formula) equals fluid_state with the
    hydrostatic pressure under its surface."""
    from pathlib import Path

    from lesph.cases import load_file
    ex = load_file(Path(__file__).resolve().parents[1] / "validation" / "sloshing" /
                   "sloshing_case.py", register_it=False).module
    p = {k: v.default for k, v in ex.case.PARAMS.items()}
    s = ex.setup(p)
    P = ex.particles(p, s)
    fl = P.kind == 0
    g = ex.geometry(p)
    eta = lambda x: p["H"] + p["a"] * p["H"] * np.cos(g["k"] * x[0])      # noqa: E731
    _, rho, m = fluid_state(P.x[:, fl], s,
                            pressure=lambda x: hydrostatic_pressure(x, s, eta))
    np.testing.assert_allclose(rho, P.rho[fl], rtol=1e-15)
    np.testing.assert_allclose(m, P.m[fl], rtol=1e-15)


@pytest.mark.parametrize("kw, msg", [
    ({"velocity": lambda x: x[:1]}, r"velocity\(x\) gave shape \(1, 4\)"),
    ({"pressure": lambda x: x[0] / 0.0}, r"pressure\(x\) is not finite"),
    ({"density": lambda x: -x[0]}, r"density\(x\) must be positive"),
    ({"pressure": lambda x: x[0], "density": lambda x: x[0]}, "not both"),
    ({"velocity": lambda x: 1 / 0}, r"velocity\(x\) raised ZeroDivisionError"),
])
def test_bad_initial_states_are_one_line(kw, msg):
    x = np.array([[0.1, 0.2, 0.3, 0.4], [0.1, 0.1, 0.1, 0.1]])
    with np.errstate(divide="ignore", invalid="ignore"):
        with pytest.raises(ConfigError, match=msg) as e:
            fluid_state(x, setup(), **kw)
    assert "\n" not in str(e.value)
    with pytest.raises(ConfigError, match="gravity must lie along one axis"):
        hydrostatic_pressure(x, setup(g=(1.0, -9.81)), 0.5)
