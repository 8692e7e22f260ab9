"""What every scheme provides; the schemes themselves only compose terms into passes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..domain import Box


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
    """Time derivatives of the integrated state: dx/dt (DIM, n), du/dt (DIM, n), drho/dt (n,)."""

    dxdt: np.ndarray
    dudt: np.ndarray
    drhodt: np.ndarray


class Scheme:
    """Base class: subclasses set ``name``, ``PARAMS``, ``TERMS`` and implement ``rhs``."""

    name = ""
    PARAMS: dict = {}
    TERMS: tuple[str, ...] = ()

    def __init__(self, params: dict, setup: Setup):
        self.params = dict(params)
        self.setup = setup

    def rhs(self, x, u, rho, m, nlist, terms=None) -> Rates:  # pragma: no cover - abstract
        raise NotImplementedError

    def dt_limits(self, u, rates: Rates, cfl: dict) -> dict[str, float]:  # pragma: no cover
        raise NotImplementedError

    def after_step(self, sim) -> None:
        """Hook run at the end of every step (e.g. a density filter); default: nothing."""

    def fields(self, x, u, rho, m, nlist) -> dict[str, np.ndarray]:
        """Extra per-particle fields for snapshots (p, V and scheme-specific ones)."""
        return {}
