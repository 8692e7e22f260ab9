"""Every scheme against a brute-force NumPy evaluation of its equations (tests/schemes/dense.py), on
disordered periodic sets: 400 particles in 2D, 2 744 in 3D, random velocities, densities and
masses.  Output by output (dx/dt, du/dt, drho/dt and the closures ||D||, nu^T, nu^delta, du,
tau) and, in 2D, term by term, to 1e-12 of the largest value.  Unlike the conservation tests,
this catches a wrong but symmetric pair coefficient (alpha_ij, delta_ij) or closure.
``pytest -s`` prints the worst relative error of each output.
"""

import numpy as np
import pytest

from lesph.schemes import SCHEMES
from lesph.schemes.les import SGS_KAPPA2
from lesph.schemes.shifting import R_PST
from helpers import BE, defaults, random_state
from schemes import dense

TOL = 1e-12
STATES = {2: (20, 11), 3: (14, 12)}          # particles per side, seed
# every term of the scheme on; "delta_sph+shifting" is delta_sph with its shifting
OVER = {"ql_delta_les": {"divergence_correction": True}, "delta_sph+shifting": {"shifting": True},
        **{f"{s}+{m}": {"sgs_model": m} for s in ("ql_delta_les", "delta_les")
           for m in ("wale", "vreman", "sigma")},
        # the Morris viscous operator: alone, for the eddy viscosity alone, and for both
        "delta_sph+morris": {"viscous_operator": "morris"},
        "sps+morris": {"viscous_operator": "morris"},
        "delta_les+morris": {"viscous_operator": "morris"},
        "ql_delta_les+eddy_morris": {"eddy_operator": "morris"},
        "ql_delta_les+both_morris": {"viscous_operator": "morris", "eddy_operator": "morris",
                                     "sgs_model": "wale"}}


def state(dim):
    n, seed = STATES[dim]
    return random_state(dim, n, seed, amp=0.4, u_scale=0.5, nu=2e-3)


def constants(setup, params):
    return {"h": setup.h, "dx": setup.dx, "rho0": setup.rho0, "c0": setup.c0, "nu": setup.nu,
            "U": setup.U * params.get("shift_scale", 1.0),
            "R_pst": params.get("R_pst", R_PST if params.get("shifting") else 0.0),
            "n_pst": params.get("n_pst", 4),
            "C_S": params.get("C_S", 0.0), "C_delta": params.get("C_delta", 0.0),
            "delta": params.get("delta", 0.0), "C_s": params.get("C_s", 0.0),
            "C_I": params.get("C_I", 0.0),
            "sgs_model": params.get("sgs_model", "smagorinsky"),
            "viscous_operator": params.get("viscous_operator", "monaghan_gingold"),
            "eddy_operator": params.get("eddy_operator", "monaghan_gingold"),
            "kappa2": SGS_KAPPA2[params.get("sgs_model", "smagorinsky")]}


def reference(name, setup, params, pairs, u, rho, m):
    c = constants(setup, params)
    if name == "sps":
        return dense.sps(pairs, u, rho, m, c)
    return dense.delta_family(pairs, u, rho, m, c,
                              shifting=name == "ql_delta_les" or params.get("shifting", False),
                              corrected_psi=name != "delta_les",
                              constant_delta=name == "delta_sph")


def rel(a, b) -> float:
    return float(np.abs(np.asarray(a) - b).max() / np.abs(b).max())


@pytest.fixture(scope="module", params=[2, 3])
def states(request):
    st = state(request.param)
    setup, x = st[0], st[2]
    return request.param, st, dense.Pairs(x, setup.box.length, setup.h)


# the Morris variants: both parts of ql_delta_les's (with WALE) in the default run; the others
# take the same code paths one at a time, and sps's (its Lo-Shao term with eta = 0) is also
# checked against the dense terms by tests/test_budget.py's powers: under -m slow (CI time)
SLOW = ("delta_sph+morris", "delta_les+morris", "ql_delta_les+eddy_morris", "sps+morris")


@pytest.mark.parametrize("case", ["ql_delta_les", "delta_les", "delta_sph", "delta_sph+shifting",
                                  "sps", "ql_delta_les+wale", "ql_delta_les+vreman",
                                  "ql_delta_les+sigma", "delta_les+wale", "delta_les+vreman",
                                  "delta_les+sigma", "ql_delta_les+both_morris"]
                         + [pytest.param(c, marks=pytest.mark.slow) for c in SLOW])
def test_scheme_equals_dense_reference(case, states):
    dim, (setup, nl, x, u, rho, m), pairs = states
    name = case.split("+")[0]
    cls = SCHEMES[name]
    params = defaults(cls, **OVER.get(case, {}))
    sch = cls(params, setup, BE)
    ref = reference(name, setup, params, pairs, u, rho, m)
    r = sch.rhs(x, u, rho, m, nl)
    terms = ref["terms"]
    assert ("du" in sch.last) == (name == "ql_delta_les" or case == "delta_sph+shifting")
    errs = {"dx/dt": rel(r.dxdt, ref["dxdt"]),
            "du/dt": rel(r.dudt, sum(v for (k, t), v in terms.items()
                                     if k == "dudt" and t in sch.default_terms())),
            "drho/dt": rel(r.drhodt, sum(v for (k, t), v in terms.items()
                                         if k == "drhodt" and t in sch.default_terms()))}
    last = sch.last
    if name == "sps":
        tau = np.stack([ref["tau_over_rho"][:, a, b] / rho for a in range(dim)
                        for b in range(dim)])
        errs |= {"|S|": rel(last["S_norm"], ref["S_norm"]), "nu_t": rel(last["nu_t"], ref["nu_t"]),
                 "tau/rho^2": rel(last["A"], tau)}
    elif name != "delta_sph":
        errs |= {"||D||": rel(last["D_norm"], ref["D_norm"]),
                 "nu^delta": rel(last["nu_delta"], ref["nu_delta"])}
        if case.endswith("+sigma") and dim == 2:
            # the sigma model vanishes in any plane flow: no eddy viscosity, no turbulent term
            assert np.abs(last["nu_t"]).max() == 0.0 and np.abs(ref["nu_t"]).max() == 0.0
        else:
            errs["nu^T"] = rel(last["nu_t"], ref["nu_t"])
    if "du" in last:
        errs["du"] = rel(last["du"], ref["du"])
        clamped = np.sqrt((ref["du"] ** 2).sum(axis=0)) > 0.5 * setup.U * (1 - 1e-12)
        assert 0 < clamped.sum() < clamped.size, "the clamp binds for some particles"
    if name in ("ql_delta_les", "delta_sph"):
        errs["<grad rho>^L"] = rel(last["gL"], ref["gL"])
    if dim == 2:
        # term by term: each term alone, against its dense contribution
        for t in sch.TERMS:
            rt = sch.rhs(x, u, rho, m, nl, (t,))
            for key, got in (("dudt", rt.dudt), ("drhodt", rt.drhodt)):
                want = terms.get((key, t))
                if want is not None and np.abs(want).max() > 0:
                    errs[f"{key} [{t}]"] = rel(got, want)
                else:
                    assert np.abs(got).max() == 0.0, (key, t)
    print(f"\n{case} {dim}D, N = {x.shape[1]}: " + ", ".join(f"{k} {v:.1e}"
                                                            for k, v in errs.items()))
    assert max(errs.values()) < TOL, errs


def test_shift_scale_scales_the_shifting_speed_and_its_clamp(states):
    """ql_delta_les with shift_scale f = 0.3 against the dense reference with U -> f U in the
    shifting law (prefactor and clamp): du, dx/dt and the rates (the shifting terms) to 1e-12,
    and the clamp binds at f U/2 for some particles but not all."""
    dim, (setup, nl, x, u, rho, m), pairs = states
    cls = SCHEMES["ql_delta_les"]
    params = defaults(cls, shift_scale=0.3)
    sch = cls(params, setup, BE)
    ref = reference("ql_delta_les", setup, params, pairs, u, rho, m)
    r = sch.rhs(x, u, rho, m, nl)
    on = sch.default_terms()
    errs = {"du": rel(sch.last["du"], ref["du"]), "dx/dt": rel(r.dxdt, ref["dxdt"]),
            "du/dt": rel(r.dudt, sum(v for (k, t), v in ref["terms"].items()
                                     if k == "dudt" and t in on)),
            "drho/dt": rel(r.drhodt, sum(v for (k, t), v in ref["terms"].items()
                                         if k == "drhodt" and t in on))}
    assert max(errs.values()) < TOL, errs
    norms = np.sqrt((sch.last["du"] ** 2).sum(axis=0))
    assert norms.max() <= 0.15 * setup.U * (1 + 1e-12)
    assert 0 < (norms > 0.15 * setup.U * (1 - 1e-12)).sum() < norms.size
    full = cls(defaults(cls), setup, BE)
    full.rhs(x, u, rho, m, nl)
    assert not np.allclose(full.last["du"], sch.last["du"])
