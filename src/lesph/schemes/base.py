"""What every scheme provides; the schemes themselves only declare their stage lists."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..domain import Box
from ..gather import MATRIX, SCALAR, VECTOR, body, inputs, outputs
from .. import motion
from ..halo import Halo
from ..operators import geometry
from ..physics.eos import particle_volume_i, pressure_linear_i
from ..physics.timestep import dt_acoustic, dt_force, dt_viscous
from . import walls
from .stages import Pass, allocate, check_stages, run_stages, term_weight


@dataclass(frozen=True)
class Setup:
    """Physical and discretisation constants a scheme is built with (SI units)."""

    dim: int
    box: Box
    dx: float      # initial mean particle spacing
    h: float       # smoothing length (kernel radius R = 2h)
    rho0: float    # reference density
    c0: float      # artificial sound speed
    nu: float      # kinematic viscosity
    U: float       # reference velocity (U_max of the case)
    walls: bool = False                 # the case has wall particles (lesph.schemes.walls)
    g: tuple[float, ...] | None = None  # body force per unit mass (m/s^2); walls only
    free_surface: bool = False          # the fluid has a free surface (lesph.schemes.free_surface)
    free_slip: bool = False             # the walls are free-slip (else no-slip)

    @property
    def body_force(self) -> tuple[float, ...]:
        """g as a tuple of DIM components (zeros without one)."""
        return tuple(self.g) if self.g is not None else (0.0,) * self.dim


@dataclass
class Rates:
    """Time derivatives of the integrated state: dx/dt (DIM, n), du/dt (DIM, n), drho/dt (n,);
    with the energy budget on, also ``power_i``: P_X of every term X of the scheme's
    BUDGET_TERMS on each owned particle (W, (n_owned, terms)), and ``sum``, the exact,
    order-independent sum over particles of every process (:meth:`lesph.halo.Halo.sum`)
    [docs/physics.md §7]."""

    dxdt: np.ndarray
    dudt: np.ndarray
    drhodt: np.ndarray
    power_i: np.ndarray | None = None
    sum: Callable | None = None

    @property
    def power(self) -> np.ndarray | None:
        """P_X summed over particles (W), or None without the budget."""
        return None if self.power_i is None else self.sum(self.power_i, axis=0)


EOSIn = inputs("EOSIn", "rho m rho0 c0", __name__, geometry=False)
EOSOut = outputs("EOSOut", __name__, p=SCALAR, V=SCALAR)


@lru_cache(maxsize=None)
def eos_body():
    @body(stage="base.eos")
    def eos(i, P, O):
        O.p[i] = pressure_linear_i(P.rho[i], P.rho0, P.c0)
        O.V[i] = particle_volume_i(P.m[i], P.rho[i])
    return eos


EOS = Pass("eos", lambda scheme, terms: eos_body(), EOSIn, EOSOut,
           source="p_i = c0^2 (rho_i - rho0), V_i = m_i / rho_i  [docs/physics.md §6.1]")


class Scheme:
    """Base class: subclasses set ``name``, ``label``, ``PARAMS``, ``TERMS``, ``BUDGET_TERMS``,
    ``STAGES`` (the passes of one right-hand side, in order), ``RATES`` (the fields that are
    dx/dt, du/dt and drho/dt) and ``SNAPSHOT`` (fields written to snapshots, by output name),
    and extend :meth:`constants` with the scalars their bodies take.

    Shared here: the driver of the stage list (:meth:`rhs`), the check of a term selection, the
    time-step rule (acoustic, viscous with nu + max eddy viscosity, force, plus scheme limits)
    and the snapshot fields.

    Energy budget: with ``budget = True`` the right-hand side also returns the power of each
    term in BUDGET_TERMS, computed in the same pair loop by the same term functions
    (:func:`lesph.physics.energy.term_power_i`) and summed over particles by the backend.
    """

    name = ""
    label = ""
    PARAMS: dict = {}
    TERMS: tuple[str, ...] = ()
    BUDGET_TERMS: tuple[str, ...] = ()
    STAGES: tuple[Pass, ...] = ()
    RATES = ("u", "acc", "drho")
    SNAPSHOT: dict[str, str] = {}
    WEIGHTED_TERMS: tuple[str, ...] = ()          # terms whose run-time weights w_<term> bodies read
    EXTRA_STAGES: dict[str, tuple[Pass, ...]] = {}   # stage lists run outside the RHS (filters)

    def __init__(self, params: dict, setup: Setup, backend, halo: Halo | None = None):
        self.params = dict(params)
        self.setup = setup
        self.dim = setup.dim
        self.backend = backend
        self.halo = halo or Halo(backend)
        self.budget = False
        # moving wall bodies (lesph.motion): set by the simulation before the first right-hand
        # side; the wall passes compile their motion terms only then
        self.motion = False
        self.rotation = False
        # with walls, the stage list completed by the wall passes and the body force, whose
        # power is one more budget term  [lesph.schemes.walls]
        self.stages, self.rate_fields = (
            walls.complete(self.STAGES, self.RATES, setup.free_surface) if setup.walls
            else (self.STAGES, self.RATES))
        self.budget_terms = self.BUDGET_TERMS + ((walls.BODY_FORCE,) if setup.walls else ())
        self.consts = self.constants() | {term_weight(t): 1.0 for t in self.WEIGHTED_TERMS}
        check_stages(self.name, self.stages, self.consts)
        for stages in self.EXTRA_STAGES.values():
            check_stages(self.name, stages, self.consts)
        self.scalars: dict = {}        # reductions of the last right-hand side
        self.last: dict | None = None  # every field of the last right-hand side
        self._bodies: dict = {}
        self._outs: dict = {}
        self._held: dict = {}          # per stage list: the per-step passes' owned outputs

    def constants(self) -> dict:
        """Scalar inputs of the bodies, by name."""
        s = self.setup
        # g: zeros without walls (a periodic case has no body force; its bodies never read it)
        return {"rho0": s.rho0, "c0": s.c0, "nu": s.nu,
                "g": self.backend.constant(np.array(s.body_force, dtype=np.float64))} \
            | {k: self.backend.constant(v)
               for k, v in motion.table({}, 0.0, 0.0, s.dim, 0).items()}

    def set_body_motion(self, tables: dict) -> None:
        """The moving wall bodies' kinematic tables at the coming right-hand side's time
        (:func:`lesph.motion.table`)."""
        be = self.backend
        for k, v in tables.items():
            self.consts[k] = be.constant(np.ascontiguousarray(v, dtype=np.float64))

    def filters_now(self, step: int) -> bool:
        """Whether after_step will change the state at this step (outside the budget)."""
        return False

    def default_terms(self) -> tuple[str, ...]:
        return self.TERMS

    def check_terms(self, terms) -> tuple[str, ...]:
        terms = self.default_terms() if terms is None else tuple(terms)
        unknown = set(terms) - set(self.TERMS)
        if unknown:
            raise ValueError(f"unknown {self.name} terms {sorted(unknown)}; known: {self.TERMS}")
        return terms

    def compiled(self, terms) -> tuple[tuple[str, ...], bool]:
        """(terms to compile, SELECT) for a term selection: the scheme's own selection is
        compiled as such; any other subset uses one body of all TERMS with run-time weights
        (so that term-by-term evaluations do not compile a body per subset)."""
        if set(terms) == set(self.default_terms()):
            return tuple(terms), False
        return self.TERMS, True

    def rhs(self, x, u, rho, m, nlist, terms=None, kind=None, stage: int = 0, N=None,
            body=None) -> Rates:
        """The rates of the selected terms (default: the scheme's), by walking the stage list
        (STAGES, completed by the wall passes in a case with walls, whose particle kinds
        ``kind``, wall normal projectors ``N`` and moving bodies ``body`` it then needs).  ``stage``: the Runge-Kutta stage; a later stage (> 0) holds
        the decisions of the per-step passes made by the step's first (``Pass.per_step``).

        The returned arrays are the scheme's work arrays, overwritten by the next call."""
        terms = self.check_terms(terms)
        self.consts.update({term_weight(t): float(t in terms) for t in self.WEIGHTED_TERMS})
        f = self.run("rhs", self.stages, terms, x, u, rho, m, nlist, kind, later_stage=stage > 0,
                     N=N, body=body)
        self.last = f
        dxdt, dudt, drhodt = (f[k] for k in self.rate_fields)
        if not self.budget:
            return Rates(dxdt, dudt, drhodt)
        return Rates(dxdt, dudt, drhodt, self.scalars["power"], self.halo.sum)

    def run(self, key: str, stages, terms, x, u, rho, m, nlist, kind=None,
            later_stage: bool = False, N=None, body=None) -> dict:
        """Every field of the stage list ``stages`` (named ``key``) on this state; the bodies
        and work arrays are made once per (terms, budget) and per particle count."""
        if kind is None or N is None or body is None:
            if self.setup.walls:
                raise ValueError("a case with walls needs the particle kinds, normals and "
                                 "bodies")
            kind = self._all_fluid(x.shape[1]) if kind is None else kind
            N = self._no_normals(x.shape[1])
            body = self._all_fluid(x.shape[1])
        bkey = (key, terms, self.budget)
        if bkey not in self._bodies:
            self._bodies[bkey] = [p.body(self, terms) for p in stages]
        n = x.shape[1]
        okey = (key, n, self.budget)
        if okey not in self._outs:
            self._outs = {k: o for k, o in self._outs.items() if k[1] == n} | {okey: [
                allocate(self.backend, p.Out, n, self.dim, len(self.budget_terms), self.budget)
                for p in stages]}
        return run_stages(stages, self._bodies[bkey], self._outs[okey], self.backend, self.halo,
                          {"x": x, "u": u, "rho": rho, "m": m, "kind": kind, "N": N,
                           "body": body, "u_div": u},
                          geometry(x, nlist, self.setup.h), self.consts, self.scalars,
                          self._held.setdefault(key, {}), later_stage)

    def _all_fluid(self, n: int):
        """Kinds of n fluid particles (a periodic case: no pass reads them)."""
        if getattr(self, "_fluid_kind", None) is None or self._fluid_kind.shape[0] != n:
            self._fluid_kind = self.backend.zeros(n, dtype=np.int64)
        return self._fluid_kind

    def _no_normals(self, n: int):
        """Normal projectors of n fluid particles (zero; no pass of a periodic case reads
        them)."""
        if getattr(self, "_zero_N", None) is None or self._zero_N.shape[1] != n:
            self._zero_N = self.backend.zeros((self.dim * self.dim, n))
        return self._zero_N

    def eddy_viscosity_max(self) -> float:
        """max_i nu^T_i of the last right-hand side (0 for schemes without an LES viscosity)."""
        return float(self.scalars.get("nu_t_max", 0.0))

    def extra_dt_limits(self, cfl: dict) -> dict[str, float]:
        return {}

    def dt_limits(self, u, rates: Rates, cfl: dict) -> dict[str, float]:
        """dt limits [docs/physics.md §6.3] from the state and the first-stage rates of the step."""
        s = self.setup
        halo = self.halo
        return {
            "acoustic": dt_acoustic(cfl["acoustic"], s.h, s.c0, halo.max_norm(u)),
            "viscous": dt_viscous(cfl["viscous"], s.h, s.nu + self.eddy_viscosity_max()),
            "force": dt_force(cfl["force"], s.h, halo.max_norm(rates.dudt)),
            **self.extra_dt_limits(cfl),
        }

    def after_step(self, sim) -> None:
        """Hook run at the end of every step (e.g. a density filter); default: nothing."""

    def snapshot_components(self) -> dict[str, int]:
        """The components of each field :meth:`fields` returns (float64 all), from the passes'
        declared output kinds, without evaluating anything: 1 for a scalar, DIM for a vector,
        DIM^2 for a matrix."""
        kinds = {f: k for p in self.stages for f, k in p.Out.KINDS.items()}
        size = {SCALAR: 1, VECTOR: self.dim, MATRIX: self.dim * self.dim}
        return {"p": 1, "V": 1} | {name: size[kinds[f]] for f, name in self.SNAPSHOT.items()}

    def fields(self, x, u, rho, m, nlist, kind=None, N=None, body=None) -> dict[str, np.ndarray]:
        """Per-particle fields for snapshots, as host arrays: p, V and the scheme's SNAPSHOT
        fields, all from one right-hand side evaluated on this state (on walls: their
        extrapolated pressure and volume)."""
        self.rhs(x, u, rho, m, nlist, kind=kind, N=N, body=body)
        be = self.backend
        out = {"p": be.to_host(self.last["p"]).copy(), "V": be.to_host(self.last["V"]).copy()}
        out.update({name: be.to_host(self.last[f]).copy() for f, name in self.SNAPSHOT.items()})
        return out
