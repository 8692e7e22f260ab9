"""Energy budget [docs/physics.md §7]: term powers against brute force, pressure-work cancellation,
dissipation signs, and closure of E_K + E_C + sum Q at the order of RK4."""

import numpy as np
import pytest

from helpers import BE, defaults, disordered, periodic_box
from lesph import budget
from lesph.diagnostics import Diagnostics
from lesph.integrators import RK4
from lesph.neighbours import NeighbourList
from lesph.schemes import SCHEMES
from lesph.schemes.base import Setup
from schemes import dense
from schemes.test_reference import OVER, reference

ALL = ["ql_delta_les", "delta_les", "delta_sph", "sps"]
# delta_sph with its shifting on: the du terms in its budget (name+flag: schemes.test_reference)
VARIANTS = ALL + ["delta_sph+shifting"]


def make(case, **over):
    cls = SCHEMES[case.split("+")[0]]
    return defaults(cls, **(OVER.get(case, {}) | over)), cls


def tg_state(dim=2, n=24, seed=0, amp=0.3):
    """Taylor-Green velocity on a disordered periodic lattice, with a density perturbation."""
    x, dx = disordered(n, dim=dim, amp=amp, seed=seed)
    s, c = np.sin(2 * np.pi * x), np.cos(2 * np.pi * x)
    if dim == 2:
        u = np.vstack([s[0] * c[1], -c[0] * s[1]])
    else:
        u = np.vstack([s[0] * c[1] * c[2], -c[0] * s[1] * c[2], np.zeros_like(x[0])])
    rng = np.random.default_rng(seed + 1)
    rho = 1.0 + 0.005 * rng.uniform(-1, 1, x.shape[1])
    m = dx ** dim * np.ones(x.shape[1])
    setup = Setup(dim=dim, box=periodic_box(dim=dim), dx=dx, h=2 * dx, rho0=1.0, c0=10.0,
                  nu=1e-3, U=1.0)
    nl = NeighbourList(setup.box, 4 * dx, 0.5 * dx, BE)
    nl.build(x)
    return setup, nl, x, u, rho, m


def scheme(name, setup, on=True):
    p, cls = make(name)
    sch = cls(p, setup, BE)
    sch.budget = on
    return sch


def brute_power(dudt, drhodt, u, rho, m, p):
    """Sum_i m_i u_i . a_i + V_i (p_i/rho_i) drho_i/dt from a term's own rates."""
    return float((m * (u * dudt).sum(axis=0)).sum() + (m / rho * p / rho * drhodt).sum())


# delta_sph+shifting in 2D only: its 3D terms are checked against the dense reference in
# tests/schemes/test_reference.py, and its powers use the same loop as ql_delta_les's (CI time)
# 3D: the quasi-Lagrangian scheme in the default run, the others under -m slow (CI time; their
# 3D rates are checked against the dense references by tests/schemes/test_reference.py)
@pytest.mark.parametrize("name,dim", [(n, 2) for n in ALL] + [("ql_delta_les", 3)]
                         + [pytest.param(n, 3, marks=pytest.mark.slow)
                            for n in ALL if n != "ql_delta_les"]
                         + [(v, 2) for v in ("delta_sph+shifting", "delta_sph+morris",
                                             "sps+morris", "ql_delta_les+both_morris")])
def test_term_powers_equal_brute_force(name, dim):
    """The in-loop power of every term equals sum_i m_i u_i . a_i + V_i p_i/rho_i drho_i/dt of
    that term's rates as the brute-force NumPy reference evaluates them (tests/schemes/dense.py,
    independent of lesph's bodies); and the budget leaves the rates themselves unchanged."""
    setup, nl, x, u, rho, m = tg_state(dim=dim, n=24 if dim == 2 else 14)
    sch = scheme(name, setup)
    r = sch.rhs(x, u, rho, m, nl)
    P = dict(zip(sch.BUDGET_TERMS, r.power))
    params, _ = make(name)
    ref = reference(name.split("+")[0], setup, params, dense.Pairs(x, setup.box.length, setup.h),
                    u, rho, m)
    p = setup.c0 ** 2 * (rho - setup.rho0)
    scale = sum(abs(v) for v in P.values())
    for t in sch.default_terms():
        want = brute_power(ref["terms"].get(("dudt", t), 0.0),
                           ref["terms"].get(("drhodt", t), 0.0), u, rho, m, p)
        got = P[t] + (P.get("continuity_shift", 0.0) if t == "continuity" else 0.0)
        assert abs(got - want) <= 1e-12 * scale, (t, got, want)
    plain = scheme(name, setup, on=False)
    r0 = plain.rhs(x, u, rho, m, nl)
    # (to round-off: with the budget sums in it the loop compiles to other instructions)
    assert np.allclose(r.dudt, r0.dudt, rtol=0, atol=1e-13 * np.abs(r0.dudt).max())
    assert np.allclose(r.drhodt, r0.drhodt, rtol=0, atol=1e-13 * np.abs(r0.drhodt).max())


@pytest.mark.parametrize("name", ALL + ["ql_delta_les+both_morris"])
def test_pressure_work_and_dissipation_signs(name):
    """Pressure work + u-part of continuity cancel to round-off for the delta-SPH forms (not
    for SPS's mass-flux continuity); physical and eddy viscosity only remove energy."""
    setup, nl, x, u, rho, m = tg_state(seed=3)
    sch = scheme(name, setup)
    P = dict(zip(sch.BUDGET_TERMS, sch.rhs(x, u, rho, m, nl).power))
    pw = P["pressure"] + P["continuity"]
    rel = abs(pw) / abs(P["pressure"])
    print(f"{name}: |P_pressure + P_continuity| / |P_pressure| = {rel:.2e}")
    if name == "sps":
        assert rel > 1e-6
    else:
        assert rel < 1e-12
    assert P["viscous"] < 0
    if "turbulent" in P:
        assert P["turbulent"] < 0


def closure_residual(name, C, T=0.2, terms=None):
    """(E_K + E_C)(T) + sum Q(T) - (E_K + E_C)(0), relative to E_K(0), with fixed
    dt = C h/(c0 + U) (the budget integrated with the RK4 weights)."""
    setup, nl, x, u, rho, m = tg_state()
    sch = scheme(name, setup)

    def rhs(x, u, r, s):
        if not nl.valid(x):
            nl.build(x)
        return sch.rhs(x, u, r, m, nl, terms)

    N = int(np.ceil(T / (C * setup.h / (setup.c0 + setup.U))))
    e = Diagnostics(BE, setup.dim).summary(u, rho, m, setup.rho0, setup.c0)
    E0, EK0 = e["E_K"] + e["E_C"], e["E_K"]
    rk, work = RK4(BE), np.zeros(len(sch.BUDGET_TERMS))
    for _ in range(N):
        x, u, rho = rk.step(x, u, rho, T / N, rhs, setup.box.wrap)
        work += T / N * rk.power
    e = Diagnostics(BE, setup.dim).summary(u, rho, m, setup.rho0, setup.c0)
    Q = budget.heats(work, sch.BUDGET_TERMS)
    return budget.closure_residual(e["E_K"], e["E_C"], Q, E0) / EK0, Q


# the time steps C h/(c0+U) of the order test and the order its residual must show.
# delta_sph+shifting is pre-asymptotic at C = 1 (its residual changes sign between C = 1 and
# 1/2; measured over C = 1 ... 1/16: -2.5e-5, 4.5e-6, 5.7e-7, 4.5e-8, 3.1e-9, orders 3.0, 3.7,
# 3.8; ql_delta_les: 1.9e-3, 4.7e-5, 2.3e-6, 1.3e-7, 8.2e-9), so it is taken two halvings later
ORDER_STEPS = {"delta_sph+shifting": ((0.25, 0.125, 0.0625), 3.6)}


@pytest.mark.parametrize("name,terms", [("delta_les", ("continuity", "pressure"))] +
                         [(n, None) for n in VARIANTS + ["ql_delta_les+both_morris"]])
def test_budget_closes_at_rk4_order(name, terms):
    """Residual of E_K + E_C + sum Q over dt = C h/(c0+U), C = 1, 1/2, 1/4: falls at least
    as fast as dt^3.8 (RK4; the conservative subset falls as dt^5, the local energy error of
    RK4 on oscillatory modes being O(dt^6)); delta_sph+shifting over C = 1/4 ... 1/16, as
    dt^3.6 (ORDER_STEPS).  A term missing from the budget would leave an O(1) residual
    instead."""
    Cs, order = ORDER_STEPS.get(name, ((1.0, 0.5, 0.25), 3.8))
    res = [closure_residual(name, C, terms=terms)[0] for C in Cs]
    orders = [np.log2(abs(res[i] / res[i + 1])) for i in range(2)]
    print(f"{name} {terms or 'all terms'}: residual/E_K(0) = "
          + ", ".join(f"{r:.2e}" for r in res) + "; orders " + ", ".join(f"{o:.1f}" for o in orders))
    assert min(orders) > order
    assert abs(res[-1]) < 1e-5


def test_heat_groups():
    Q = budget.heats([1.0, -2.0, -3.0, 0.5], ("pressure", "viscous", "continuity_shift",
                                              "continuity"), q_filter=0.25)
    assert Q == {"Q_nu": 2.0, "Q_T": 0.0, "Q_delta": 0.0, "Q_PST": 3.0, "Q_p": -1.5,
                 "Q_g": 0.0, "Q_filter": 0.25}
    with pytest.raises(KeyError, match="no heat group"):
        budget.group_of("gravity")


@pytest.mark.parametrize("name", ALL)
def test_every_budget_term_has_a_group(name):
    for t in SCHEMES[name].BUDGET_TERMS:
        assert budget.group_of(t) in budget.HEATS
