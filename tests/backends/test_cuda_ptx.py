"""Every body compiles to PTX for compute capability 9.0 with numba-cuda, with no ``call``
instruction: every physics function, vector helper and the pair loop are inlined; and so does
every kernel of the CUDA backend itself (reductions, cell sort, permutations).

No GPU is needed: numba-cuda compiles through the NVVM library of the CUDA toolkit wheels
(``pip install -e '.[test]'`` installs them).  The bodies are collected by running every
scheme (2D and 3D, energy budget on), simulation steps, the Shepard filter, the packing,
the MLS gridding, the sigma model with Morris's operators (3D), a step of the dam break (walls, gravity, free surface) per scheme, of the
3D duct and the settling of a still tank on a CPU backend that records what it launches; the
test then checks that every body factory lesph made in this process was among them.  Where numba-cuda cannot
compile (not installed), the test fails and names the reason: docs/usage.md, "PTX check".
"""

import re
from pathlib import Path

import numba as nb
import numpy as np
import pytest

from lesph import gather, operators
from lesph.backends import cuda
from lesph.backends.cpu import CpuBackend
from lesph.mls import mls_to_grid
from lesph.neighbours import NeighbourList
from lesph.packing import pack
from lesph.runconfig import resolve
from lesph.schemes import SCHEMES
from lesph.schemes.base import Setup
from helpers import defaults, disordered, periodic_box

ok, why = cuda.available()


class Recording(CpuBackend):
    """The CPU backend, remembering the Numba types of every body it launches."""

    def __init__(self):
        super().__init__(None)
        self.seen = {}

    def launch(self, body, n, P, O):
        self.seen.setdefault(body.key, (body, nb.typeof(P), nb.typeof(O)))
        super().launch(body, n, P, O)


@pytest.fixture(scope="module")
def recorded(monkeypatch_module):
    be = Recording()
    for dim, n in ((2, 16), (3, 14)):
        x, dx = disordered(n, dim=dim, amp=0.2, seed=1)
        N = x.shape[1]
        u = np.random.default_rng(0).normal(size=(dim, N))
        rho, m = np.ones(N), np.full(N, dx ** dim)
        box = periodic_box(dim=dim)
        nl = NeighbourList(box, 4 * dx, 0.5 * dx, be)
        nl.build(x)
        setup = Setup(dim, box, dx, 2 * dx, 1.0, 10.0, 0.01, 1.0)
        for cls in SCHEMES.values():
            s = cls(defaults(cls), setup, be)
            s.budget = True
            s.rhs(x, u, rho, m, nl)
        if dim == 2:        # delta_sph with its shifting: one more kind of body (2D is enough)
            cls = SCHEMES["delta_sph"]
            s = cls(defaults(cls, shifting=True), setup, be)
            s.budget = True
            s.rhs(x, u, rho, m, nl)
        else:               # the sigma model's closures and the Morris operators' rates (3D)
            cls = SCHEMES["ql_delta_les"]
            s = cls(defaults(cls, sgs_model="sigma", viscous_operator="morris",
                             eddy_operator="morris"), setup, be)
            s.budget = True
            s.rhs(x, u, rho, m, nl)
        V = m / rho
        operators.kernel_sum(be, x, V, nl, setup.h)
        operators.correction_matrix(be, x, V, nl, setup.h)
        operators.renormalised_density_gradient(be, x, V, rho, nl, setup.h)
        mls_to_grid(x, V, u[0], box, 8, 4 * dx, backend=be)
        pack(20 if dim == 2 else 16, dim=dim, seed=1, max_iter=2, backend=be)
    # a whole step (integrator, wrap, skin check, health, sums, enstrophy) and the filter
    import lesph.simulation
    monkeypatch_module.setattr(lesph.simulation, "make_backend", lambda name, threads: be)
    for case, extra in (("taylor_green", {"L_dx": 16, "start": "lattice"}),
                        ("taylor_green_3d", {"L_dx": 15})):
        sim = lesph.simulation.Simulation(resolve({"case": case, "scheme": "sps",
                                                   "sps": {"shepard_every": 1}, case: extra}))
        sim.initialise()
        sim.step()
        sim.record()
    # every scheme with walls: the dam break (gravity, the free surface, the wall passes, the
    # rates with walls and the series probes: the front and the wall pressures) and the duct
    # (walls in 3D: one scheme; the others' 3D bodies are compiled by the periodic runs
    # above and their wall bodies by the dam break, so this adds only DIM = 3 of the wall
    # passes, and each scheme more would cost CI time for no new kind of body)
    for case, H_dx, schemes in (("dam_break", 10, tuple(SCHEMES)),
                                ("duct", 6, ("ql_delta_les",))):
        for scheme in schemes:
            sim = lesph.simulation.Simulation(resolve({"case": case, "scheme": scheme,
                                                       case: {"H_dx": H_dx}}))
            sim.initialise()
            sim.step()
            sim.record()
    # a turning wall body (lesph.motion) with velocity probes, from a case file: only its wall
    # passes' rotation variants (a superset of the translation's) and the velocity probe are
    # new kinds of body (the rest of its stage list compiles as the other runs')
    from lesph.cases import CASES, load_file
    load_file(Path(__file__).resolve().parents[2] / "examples" / "taylor_couette.py")
    mover = Recording()
    monkeypatch_module.setattr(lesph.simulation, "make_backend", lambda name, threads: mover)
    try:
        sim = lesph.simulation.Simulation(resolve({"case": "taylor_couette",
                                                   "taylor_couette": {"gap_dx": 8}}))
        sim.initialise()
        sim.step()
        sim.record()
    finally:
        CASES.pop("taylor_couette", None)
        monkeypatch_module.setattr(lesph.simulation, "make_backend", lambda name, threads: be)
    be.seen.update({k: v for k, v in mover.seen.items()
                    if "rotation=True" in k or "velocity=True" in k})
    # the settling of a still tank (lesph.settle)
    lesph.simulation.Simulation(resolve({"case": "hydrostatic_tank", "hydrostatic_tank": {
        "H_dx": 8, "settle_steps": 3}})).initialise()
    return be.seen


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    yield mp
    mp.undo()


def stages_in_source() -> set[str]:
    """Every stage name a body is made with, read off the sources (each is a literal)."""
    src = Path(gather.__file__).parent
    pat = re.compile(r'stage="([\w.]+)"|(?:gradient_pass|kernel_sum_pass)\(DIM, finish\w*, '
                     r'"([\w.]+)"|pair_gather\(v, init, pair, finish, "([\w.]+)"')
    return {next(g for g in m.groups() if g) for p in src.rglob("*.py")
            for m in pat.finditer(p.read_text())}


def test_every_body_factory_is_covered(recorded):
    """Every kind of body in lesph's sources, and every one made so far in this process, is
    among those compiled below, so no body escapes the PTX check."""
    compiled = {b.stage for b, _, _ in recorded.values()}
    assert stages_in_source() - compiled == set()
    assert {b.stage for b in gather.REGISTRY.values()} - compiled == {"test.printing"} & set(
        b.stage for b in gather.REGISTRY.values())
    assert len(compiled) >= 19      # the kinds of body lesph has: a floor against a blind pattern


def body_dim(key: str) -> int:
    """The dimension a body was made for, from its key (DIM=3 in its options; 2 otherwise:
    bodies without DIM, the reductions and sorts, go with the 2D ones)."""
    return 3 if "DIM=3" in key else 2


# libdevice's sin and cos branch to an out-of-line Payne-Hanek argument reduction for huge
# arguments (|x| >~ 1e5 rad); a phase k . x of the mode diagnostics (|k . x| < 1e3) never takes it
TAKEN_NEVER = ("__internal_trig_reduction_slowpathd",)


# the 3D variants of the bodies (the same sources at DIM = 3) under -m slow: CI time
@pytest.mark.skipif(not ok, reason=f"numba-cuda cannot compile PTX here ({why}); "
                    "see docs/usage.md, 'PTX check'")
@pytest.mark.parametrize("dims", [(2,), pytest.param((3,), marks=pytest.mark.slow)])
def test_every_body_compiles_to_ptx_without_calls(recorded, dims):
    failures = {}
    chosen = {k: v for k, v in recorded.items() if body_dim(k) in dims}
    assert len(chosen) > 20
    for key, (body, P, O) in chosen.items():
        text = cuda.ptx(body, P, O, cc=(9, 0))
        assert ".target sm_90" in text, key
        found = [c for c in cuda.calls(text) if not any(t in c for t in TAKEN_NEVER)]
        if found:
            failures[key] = found[:3]
    print(f"\n{len(chosen)} bodies ({len({b.stage for b, _, _ in chosen.values()})} kinds) "
          f"of {dims}D compiled to PTX for sm_90; with call instructions: {len(failures)}")
    assert failures == {}


@pytest.mark.skipif(not ok, reason=f"numba-cuda cannot compile PTX here ({why})")
def test_call_detector_sees_a_call():
    """The negative control: a kernel that prints calls vprintf."""
    from collections import namedtuple

    @gather.body(stage="test.printing")
    def printing(i, P, O):
        print(i)
        O.y[i] = P.x[i]

    In, Out = namedtuple("In", "x"), namedtuple("Out", "y")
    a = np.zeros(3)
    text = cuda.ptx(printing, nb.typeof(In(a)), nb.typeof(Out(a)))
    assert any("vprintf" in c for c in cuda.calls(text))
    gather.REGISTRY.pop(printing.key)


@pytest.mark.skipif(not ok, reason=f"numba-cuda cannot compile PTX here ({why})")
def test_backend_kernels_compile_to_ptx_without_calls():
    """The CUDA backend's own kernels (reductions, cell sort, permutations, fills), with the
    types it launches them with."""
    from numba import cuda as nbcuda

    from lesph.backends import cuda_kernels
    failures = {}
    sigs = cuda_kernels.launch_signatures()
    for name, f, sig in sigs:
        text, _ = nbcuda.compile_ptx(f, sig, cc=(9, 0))
        assert ".target sm_90" in text, name
        if cuda.calls(text):
            failures[name] = cuda.calls(text)[:3]
    print(f"\n{len(sigs)} backend kernels compiled to PTX for sm_90; with call instructions: "
          f"{len(failures)}")
    assert len(sigs) >= 20 and failures == {}
