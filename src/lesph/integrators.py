"""Explicit Runge-Kutta time stepping on the state (x, u, rho), independent of the scheme.

Butcher tableaux are class attributes (as in Dedalus).  ``step`` calls ``rhs(x, u, rho)`` once
per stage, where the stage state is y_s = y_n + dt a_{s,s-1} k_{s-1}, then
y_{n+1} = y_n + dt sum_s b_s k_s.  Positions are wrapped into the periodic box after every stage
update (``wrap``).
"""

from __future__ import annotations

import numba as nb
import numpy as np



class RungeKutta:
    """Explicit RK whose stage states each use only the previous stage's rates
    (a_sk = 0 for k < s - 1, as in classical RK4): then no stage rates need to be kept.

    Storage: the stage state (one copy of x, u, rho) and the new state, which accumulates
    y_n + dt sum_s b_s k_s as the stages come (in the order s = 0, 1, ...).  The rates a
    scheme returns are consumed before its next evaluation, so it may hand back its own work
    arrays.
    """

    A: tuple = ()
    b: tuple = ()
    c: tuple = ()
    order = 0

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        for s, row in enumerate(cls.A):
            if any(a != 0.0 for a in row[:-1]) or len(row) != s:
                raise TypeError(f"{cls.__name__}: stage {s} uses rates other than the "
                                "previous stage's; this integrator keeps only those")

    @property
    def stages(self) -> int:
        return len(self.b)

    def _stage_buffers(self, x, rho):
        key = (x.shape, rho.shape)
        if getattr(self, "_key", None) != key:
            self._key = key
            self._stage = (np.empty(x.shape), np.empty(x.shape), np.empty(rho.shape))
        return self._stage

    def step(self, x, u, rho, dt, rhs, wrap, first_rates=None):
        """Advance (x, u, rho) by dt; returns new arrays (the inputs are not modified).

        ``rhs(x, u, rho, stage)`` returns a :class:`lesph.schemes.base.Rates`.
        ``first_rates`` reuses a first-stage evaluation the caller already has (it needs it
        for the time step).  If the rates carry term powers, ``self.power`` is sum_s b_s P_s
        afterwards, so that dt * power integrates the budget with the method's own weights
        [spec §9.1]: the budget is then exact for an augmented variable dQ/dt = P, and
        E - E(0) - Q is the method's error (4th order for RK4).
        """
        xs, us, rs = self._stage_buffers(x, rho)
        new = (x.copy(), u.copy(), rho.copy())
        self.power = None
        k = first_rates if first_rates is not None else rhs(x, u, rho, 0)
        for s in range(self.stages):
            if s > 0:
                k = rhs(xs, us, rs, s)
            rates = (k.dxdt, k.dudt, k.drhodt)
            # y_{n+1} = y_n + sum_s (dt b_s) k_s, summed in stage order
            for y, r in zip(new, rates):
                _axpy(y.reshape(-1), dt * self.b[s], r.reshape(-1))
            if k.power is not None:
                # the quadrature of the budget: the step's weights applied to the stage powers
                w = self.b[s] * k.power
                self.power = w if self.power is None else self.power + w
            if s + 1 < self.stages:
                # the next stage state y_n + dt a_{s+1,s} k_s; x first: a scheme's dx/dt may
                # be the stage velocity array itself (dx/dt = u), overwritten next
                a = dt * self.A[s + 1][s]
                for ys, y0, r in zip((xs, us, rs), (x, u, rho), rates):
                    np.copyto(ys, y0)
                    if a != 0.0:
                        _axpy(ys.reshape(-1), a, r.reshape(-1))
                wrap(xs)
        wrap(new[0])
        return new


@nb.njit(cache=True)
def _axpy(y, a, x):
    for i in range(y.size):
        y[i] += a * x[i]


class RK4(RungeKutta):
    """Classical 4th-order Runge-Kutta [spec §2.5]."""

    A = ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0))
    b = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)
    c = (0.0, 0.5, 0.5, 1.0)
    order = 4


INTEGRATORS = {"rk4": RK4}
