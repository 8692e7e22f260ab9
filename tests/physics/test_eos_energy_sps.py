"""Equation of state, compressible energy, term power, SPS stress, packing kick, dt limits."""

import math

import pytest

from lesph.physics.energy import term_power_i
from lesph.physics.eos import compressible_energy_i, particle_volume_i, pressure_linear_i
from lesph.physics.packing import packing_damping, packing_kick_i
from lesph.physics.sps import (laminar_viscosity_lo_shao_ij, mass_flux_continuity_ij,
                               shepard_density_i, sps_stress_component_i)
from lesph.physics.timestep import dt_acoustic, dt_force, dt_viscous


def test_eos_and_compressible_energy():
    c0, rho0 = 10.0, 1.0
    assert pressure_linear_i(1.01, rho0, c0) == pytest.approx(1.0)
    assert particle_volume_i(2.0, 4.0) == 0.5
    # de/drho = p/rho^2 (so that d(m e)/dt = V p/rho drho/dt)
    rho, eps = 1.013, 1e-6
    de = (compressible_energy_i(rho + eps, rho0, c0) - compressible_energy_i(rho - eps, rho0, c0))
    assert de / (2 * eps) == pytest.approx(pressure_linear_i(rho, rho0, c0) / rho ** 2, rel=1e-8)
    assert compressible_energy_i(rho0, rho0, c0) == 0.0


def test_term_power():
    assert term_power_i(2.0, 0.5, 0.1, 3.0) == pytest.approx(1.3)


def test_sps_stress_and_viscosity():
    # tau_ab/rho = 2 nu_t S_ab - (2/3)(nu_t tr S + C_I Delta^2 |S|^2) delta_ab
    assert sps_stress_component_i(0.3, 0.0, 0.1, 0.2, 0.0066, 0.5, 2.0) == pytest.approx(0.12)
    want = 2 * 0.2 * 0.3 - (2 / 3) * (0.2 * 0.1 + 0.0066 * 0.25 * 4.0)
    assert sps_stress_component_i(0.3, 1.0, 0.1, 0.2, 0.0066, 0.5, 2.0) == pytest.approx(want)
    # Lo-Shao: symmetric once multiplied by m_i, and <= 0 for x_ij . grad W <= 0
    c_ij = laminar_viscosity_lo_shao_ij(0.01, 1.3, 1.0, 1.1, -2.0, 0.04, 1e-4)
    c_ji = laminar_viscosity_lo_shao_ij(0.01, 0.9, 1.1, 1.0, -2.0, 0.04, 1e-4)
    assert 0.9 * c_ij == pytest.approx(1.3 * c_ji) and c_ij < 0
    assert mass_flux_continuity_ij(2.0, 0.25) == 0.5 and shepard_density_i(2.0, 4.0) == 0.5


def test_packing_kick_and_dt_limits():
    damping = packing_damping(10.0, 0.01)
    assert packing_kick_i(1.0, 2.0, 0.01, 3.0, damping) == pytest.approx((1.0 - 0.06) / 1.1)
    assert dt_acoustic(1.5, 0.02, 10.0, 1.0) == pytest.approx(1.5 * 0.02 / 11.0)
    assert dt_viscous(0.125, 0.02, 0.0) == math.inf
    assert dt_force(0.25, 0.02, 0.0) == math.inf
    assert dt_force(0.25, 0.02, 2.0) == pytest.approx(0.25 * 0.1)
