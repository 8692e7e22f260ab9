"""What every scheme provides; the schemes themselves only compose terms into passes."""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from ..backends import cpu
from ..domain import Box
from ..physics.eos import pressure_linear_i
from ..physics.timestep import dt_acoustic, dt_force, dt_viscous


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


@dataclass
class Rates:
    """Time derivatives of the integrated state: dx/dt (DIM, n), du/dt (DIM, n), drho/dt (n,);
    with the energy budget on, also ``power``: P_X of every term X of the scheme's BUDGET_TERMS
    (W, summed over particles) [spec §9.1]."""

    dxdt: np.ndarray
    dudt: np.ndarray
    drhodt: np.ndarray
    power: np.ndarray | None = None


EOSIn = namedtuple("EOSIn", "rho m rho0 c0")
EOSOut = namedtuple("EOSOut", "p V")


@cpu.body()
def eos_body(i, P, O):
    """p_i from the linear EOS and V_i = m_i / rho_i."""
    O.p[i] = pressure_linear_i(P.rho[i], P.rho0, P.c0)
    O.V[i] = P.m[i] / P.rho[i]


class Scheme:
    """Base class: subclasses set ``name``, ``PARAMS``, ``TERMS``, ``BUDGET_TERMS`` and
    implement ``rhs``.

    Shared here: the equation of state, the check of a term selection, the time-step rule of
    spec §2.6 (acoustic, viscous with nu + max eddy viscosity, force, plus scheme limits) and
    the p, V snapshot fields.

    Energy budget: with ``budget = True`` the right-hand side also returns the power of each
    term in BUDGET_TERMS (the terms of TERMS, possibly split further), computed in the same
    pair loop by the same term functions (:func:`lesph.physics.energy.term_power_i`).
    """

    name = ""
    PARAMS: dict = {}
    TERMS: tuple[str, ...] = ()
    BUDGET_TERMS: tuple[str, ...] = ()

    def __init__(self, params: dict, setup: Setup):
        self.params = dict(params)
        self.setup = setup
        self._p = self._V = None
        self.budget = False

    def term_powers(self, pw) -> np.ndarray | None:
        """P_X per budget term from the per-particle array pw (n, len(BUDGET_TERMS)), or None
        when the budget is off.  A fixed-order sum: independent of the thread count."""
        return pw.sum(axis=0) if self.budget else None

    def filters_now(self, step: int) -> bool:
        """Whether after_step will change the state at this step (outside the budget)."""
        return False

    def rhs(self, x, u, rho, m, nlist, terms=None) -> Rates:  # pragma: no cover - abstract
        raise NotImplementedError

    def default_terms(self) -> tuple[str, ...]:
        return self.TERMS

    def check_terms(self, terms) -> tuple[str, ...]:
        terms = self.default_terms() if terms is None else tuple(terms)
        unknown = set(terms) - set(self.TERMS)
        if unknown:
            raise ValueError(f"unknown {self.name} terms {sorted(unknown)}; known: {self.TERMS}")
        return terms

    def eos(self, rho, m):
        """(p, V) for every particle (work arrays of the scheme, overwritten by the next call)."""
        n = rho.size
        if self._p is None or self._p.size != n:
            self._p, self._V = np.empty(n), np.empty(n)
        s = self.setup
        cpu.launch(eos_body, n, EOSIn(rho, m, s.rho0, s.c0), EOSOut(self._p, self._V))
        return self._p, self._V

    def eddy_viscosity_max(self) -> float:
        """max_i nu^T_i of the last right-hand side (0 for schemes without an LES viscosity)."""
        return 0.0

    def extra_dt_limits(self, cfl: dict) -> dict[str, float]:
        return {}

    def dt_limits(self, u, rates: Rates, cfl: dict) -> dict[str, float]:
        """dt limits of spec §2.6 from the state and the first-stage rates of the step."""
        s = self.setup
        umax = float(np.sqrt((u * u).sum(axis=0)).max())
        amax = float(np.sqrt((rates.dudt ** 2).sum(axis=0)).max())
        return {
            "acoustic": dt_acoustic(cfl["acoustic"], s.h, s.c0, umax),
            "viscous": dt_viscous(cfl["viscous"], s.h, s.nu + self.eddy_viscosity_max()),
            "force": dt_force(cfl["force"], s.h, amax),
            **self.extra_dt_limits(cfl),
        }

    def after_step(self, sim) -> None:
        """Hook run at the end of every step (e.g. a density filter); default: nothing."""

    def extra_fields(self) -> dict[str, np.ndarray]:
        return {}

    def fields(self, x, u, rho, m, nlist) -> dict[str, np.ndarray]:
        """Per-particle fields for snapshots: p, V and the scheme's own."""
        p, V = self.eos(rho, m)
        return {"p": p.copy(), "V": V.copy(), **self.extra_fields()}
