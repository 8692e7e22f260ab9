"""The delta-LES-SPH schemes: conservation per term, closures on analytic fields, shifting."""

import numpy as np
import pytest

from lesph import kernels
from lesph.domain import Box
from lesph.neighbours import NeighbourList
from lesph.schemes.base import Setup
from lesph.schemes.delta_les import DeltaLES
from lesph.schemes.ql_delta_les import QLDeltaLES
from helpers import BE, defaults, lattice, periodic_box, random_state


STATES = [(2, 24, 0), (2, 24, 1), (3, 14, 0)]
MOMENTUM_TERMS = [("pressure",), ("viscous",), ("turbulent",), ("shifting_momentum",), None]


@pytest.mark.parametrize("dim,n,seed", STATES)
@pytest.mark.parametrize("cls,terms", [(QLDeltaLES, t) for t in MOMENTUM_TERMS] +
                         [(DeltaLES, t) for t in MOMENTUM_TERMS if t != ("shifting_momentum",)])
def test_momentum_conserved_per_term(cls, terms, dim, n, seed):
    setup, nl, x, u, rho, m = random_state(dim, n, seed)
    r = cls(defaults(cls), setup, BE).rhs(x, u, rho, m, nl, terms)
    f = m * r.dudt
    scale = np.sqrt((f * f).sum(axis=0)).sum()
    assert scale > 0
    assert np.abs(f.sum(axis=1)).max() <= 1e-13 * scale


@pytest.mark.parametrize("model", ["wale", "vreman", "sigma"])
@pytest.mark.parametrize("cls", [QLDeltaLES, DeltaLES])
def test_turbulent_term_of_every_subgrid_model_conserves_momentum(cls, model):
    """The pair coefficient is the harmonic mean of nu^T_i, nu^T_j (symmetric), so the
    turbulent term conserves momentum to round-off with any model (3D: sigma is 0 in 2D)."""
    setup, nl, x, u, rho, m = random_state(3, 14, 2)
    sch = cls(defaults(cls, sgs_model=model), setup, BE)
    r = sch.rhs(x, u, rho, m, nl, ("turbulent",))
    assert np.asarray(sch.last["nu_t"]).max() > 0
    f = m * r.dudt
    scale = np.sqrt((f * f).sum(axis=0)).sum()
    assert scale > 0 and np.abs(f.sum(axis=1)).max() <= 1e-13 * scale


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("cls", [QLDeltaLES, DeltaLES])
def test_morris_operator_conserves_linear_momentum(cls, dim):
    """With Morris's operator for both parts of alpha_ij the viscous and turbulent pair forces
    lie along u_ji with a symmetric coefficient: linear momentum to round-off.  (And the
    option is live: the viscous rates differ from Monaghan-Gingold's.)"""
    setup, nl, x, u, rho, m = random_state(dim, 14 if dim == 3 else 24, 3)
    sch = cls(defaults(cls, viscous_operator="morris", eddy_operator="morris"), setup, BE)
    f = {}
    for term in ("viscous", "turbulent"):
        f[term] = m * sch.rhs(x, u, rho, m, nl, (term,)).dudt
        scale = np.sqrt((f[term] ** 2).sum(axis=0)).sum()
        assert scale > 0 and np.abs(f[term].sum(axis=1)).max() <= 1e-13 * scale
    mg = m * cls(defaults(cls), setup, BE).rhs(x, u, rho, m, nl, ("viscous",)).dudt
    assert np.abs(mg - f["viscous"]).max() > 1e-2 * np.abs(mg).max()


@pytest.mark.parametrize("dim,n,seed", STATES)
@pytest.mark.parametrize("cls,term", [(QLDeltaLES, "diffusion"), (QLDeltaLES, "shifting_flux"),
                                      (DeltaLES, "diffusion")])
def test_volume_weighted_density_conserved(cls, term, dim, n, seed):
    setup, nl, x, u, rho, m = random_state(dim, n, seed)
    rho = 1.0 + 0.01 * np.sin(2 * np.pi * 3 * x[0]) * np.cos(2 * np.pi * 2 * x[1])
    rho += 0.002 * np.random.default_rng(seed).uniform(-1, 1, rho.size)
    r = cls(defaults(cls), setup, BE).rhs(x, u, rho, m, nl, (term,))
    s = (m / rho) * r.drhodt
    assert np.abs(s).sum() > 0
    assert abs(s.sum()) <= 1e-13 * np.abs(s).sum()


def test_divergence_correction_momentum_error_is_reported_not_zero():
    """T_i = -(rho0/rho_i) u_i <div du> is not a pair-antisymmetric term; its momentum error is
    measured here (printed with -s) and must be non-zero, i.e. the switch really adds it."""
    setup, nl, x, u, rho, m = random_state(2, 24, 0)
    sch = QLDeltaLES(defaults(QLDeltaLES, divergence_correction=True), setup, BE)
    r = sch.rhs(x, u, rho, m, nl, ("divergence_correction",))
    f = m * r.dudt
    rel = np.abs(f.sum(axis=1)).max() / np.sqrt((f * f).sum(axis=0)).sum()
    print(f"divergence_correction: |sum m a| / sum m|a| = {rel:.3e}")
    assert rel > 1e-6
    assert "divergence_correction" in sch.default_terms()
    assert "divergence_correction" not in QLDeltaLES(defaults(QLDeltaLES), setup, BE).default_terms()


@pytest.fixture(scope="module")
def packed30():
    from lesph.packing import pack
    return pack(30, dim=2, seed=4).x


@pytest.mark.parametrize("cls", [QLDeltaLES, DeltaLES])
@pytest.mark.parametrize("positions", ["disordered", "packed"])
def test_closures_on_linear_shear(cls, positions, packed30):
    """u = (gamma y, 0): ||D|| = |gamma| to round-off with the renormalised gradient, and
    nu^T, nu^delta equal (C ell)^2 |gamma|, on a disordered lattice and on packed particles.
    Box periodic in x only, so the shear is exact (the support is cut at y = 0 and 1, which
    the renormalisation absorbs)."""
    box = Box((0.0, 0.0), (1.0, 1.0), (True, False))
    setup, nl, x, u, rho, m = random_state(2, 30, 7, box=box)
    if positions == "packed":
        x = packed30.copy()
    x[1] = np.clip(x[1], 0.0, np.nextafter(1.0, 0.0))
    nl.build(x)
    gamma = -2.5
    u = np.vstack([gamma * x[1], np.zeros_like(x[1])])
    sch = cls(defaults(cls), setup, BE)
    sch.rhs(x, u, rho, m, nl)
    ell = 4 * setup.dx
    assert np.abs(sch.last["D_norm"] - abs(gamma)).max() < 1e-11
    assert np.allclose(sch.last["nu_t"], (0.12 * ell) ** 2 * abs(gamma), rtol=1e-11)
    assert np.allclose(sch.last["nu_delta"], (1.5 * ell) ** 2 * abs(gamma), rtol=1e-11)


def test_renormalised_psi_vanishes_for_linear_density():
    setup, nl, x, u, rho, m = random_state(2, 30, 4)
    rho = 1.0 + 0.01 * (x[0] - 0.3 * x[1])
    sch = QLDeltaLES(defaults(QLDeltaLES), setup, BE)
    r = sch.rhs(x, u, rho, m, nl, ("diffusion",))
    R = 4 * setup.dx
    inner = np.all((x > 2 * R) & (x < 1 - 2 * R), axis=0)
    ref = np.abs(DeltaLES(defaults(DeltaLES), setup, BE).rhs(x, u, rho, m, nl,
                                                         ("diffusion",)).drhodt[inner]).max()
    assert ref > 0                                  # the uncorrected psi does not vanish
    assert np.abs(r.drhodt[inner]).max() < 1e-10 * ref


def lattice_setup(n=24):
    x, dx = lattice(n)
    setup = Setup(dim=2, box=periodic_box(), dx=dx, h=2 * dx, rho0=1.0, c0=10.0, nu=0.01, U=1.0)
    return x, dx, setup


def shift(x, setup, u=None):
    nl = NeighbourList(setup.box, 4 * setup.dx, 0.0, BE)
    nl.build(x)
    n = x.shape[1]
    rho = np.ones(n)
    m = rho * setup.dx ** 2
    u = np.zeros((2, n)) if u is None else u
    sch = QLDeltaLES(defaults(QLDeltaLES), setup, BE)
    r = sch.rhs(x, u, rho, m, nl)
    return sch.last["du"], r


def test_shifting_zero_on_lattice():
    x, dx, setup = lattice_setup()
    du, r = shift(x, setup)
    assert np.abs(du).max() < 1e-13
    assert np.array_equal(r.dxdt, np.zeros_like(x) + du)


def test_shifting_pushes_displaced_particle_away_and_is_clamped():
    x, dx, setup = lattice_setup()
    k = 300
    x[0, k] += 0.3 * dx                           # towards its right-hand neighbour
    du, _ = shift(x, setup)
    assert du[0, k] < 0                           # pushed back, away from the crowded side
    assert abs(du[1, k]) < 1e-12 * abs(du[0, k])
    # its right-hand neighbour is pushed the other way
    right = int(np.argmin((x[0] - (x[0, k] - 0.3 * dx + dx)) ** 2 + (x[1] - x[1, k]) ** 2))
    assert du[0, right] > 0


def test_shifting_clamp_holds_and_binds_on_random_positions():
    """On uniformly random (Poisson) positions some particles have |du_hat| > U_max/2: the clamp
    must cut exactly those to U_max/2 and no particle may exceed it."""
    _, dx, setup = lattice_setup()
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 1, (2, 24 * 24))
    du, _ = shift(x, setup)
    norms = np.sqrt((du * du).sum(axis=0))
    assert norms.max() <= 0.5 * setup.U * (1 + 1e-12)
    clamped = np.isclose(norms, 0.5 * setup.U, rtol=1e-12)
    assert 0 < clamped.sum() < norms.size


def test_shifting_prefactor_uses_W_of_dx():
    h = 0.5
    a = kernels.kernel_norm(2, h)
    assert kernels.wendland_c2_W(h / 2, h, a) == pytest.approx(0.6328125 * a)
