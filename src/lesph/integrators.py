"""Explicit Runge-Kutta time stepping on the state (x, u, rho), independent of the scheme.

Butcher tableaux are class attributes (as in Dedalus).  ``step`` calls ``rhs(x, u, rho)`` once
per stage, where the stage state is y_s = y_n + dt sum_k a_sk k_k, then
y_{n+1} = y_n + dt sum_s b_s k_s.  Positions are wrapped into the periodic box after every stage
update (``wrap``).
"""

from __future__ import annotations

import numba as nb
import numpy as np



class RungeKutta:
    A: tuple = ()
    b: tuple = ()
    c: tuple = ()
    order = 0

    @property
    def stages(self) -> int:
        return len(self.b)

    def _buffers(self, x, rho):
        key = (x.shape, rho.shape)
        if getattr(self, "_key", None) != key:
            S = self.stages
            self._key = key
            self._k = [(np.empty(x.shape), np.empty(x.shape), np.empty(rho.shape))
                       for _ in range(S)]
            self._stage = (np.empty(x.shape), np.empty(x.shape), np.empty(rho.shape))
        return self._k, self._stage

    def step(self, x, u, rho, dt, rhs, wrap, first_rates=None):
        """Advance (x, u, rho) by dt; returns new arrays (the inputs are not modified).

        ``rhs(x, u, rho, stage)`` returns a :class:`lesph.schemes.base.Rates`; its arrays are
        copied at once, so a scheme may hand back its own work arrays.  ``first_rates`` reuses
        a first-stage evaluation the caller already has (it needs it for the time step).
        Stage states and stage rates live in buffers kept between steps (no allocation per
        stage).  If the rates carry term powers, ``self.power`` is sum_s b_s P_s afterwards, so
        that dt * power integrates the budget with the method's own weights [spec §9.1]: the
        budget is then exact for an augmented variable dQ/dt = P, and E - E(0) - Q is the
        method's error (4th order for RK4).
        """
        ks, (xs, us, rs) = self._buffers(x, rho)
        self.power = None
        for s in range(self.stages):
            if s == 0:
                k = first_rates if first_rates is not None else rhs(x, u, rho, 0)
            else:
                coefs = tuple(dt * a for a in self.A[s])
                _combine(xs, x, coefs, [kq[0] for kq in ks[:s]])
                _combine(us, u, coefs, [kq[1] for kq in ks[:s]])
                _combine(rs, rho, coefs, [kq[2] for kq in ks[:s]])
                wrap(xs)
                k = rhs(xs, us, rs, s)
            np.copyto(ks[s][0], k.dxdt)
            np.copyto(ks[s][1], k.dudt)
            np.copyto(ks[s][2], k.drhodt)
            if k.power is not None:
                # the quadrature of the budget: the step's weights applied to the stage powers
                w = self.b[s] * k.power
                self.power = w if self.power is None else self.power + w
        coefs = tuple(dt * b for b in self.b)
        xn, un, rn = np.empty_like(x), np.empty_like(u), np.empty_like(rho)
        _combine(xn, x, coefs, [k[0] for k in ks])
        _combine(un, u, coefs, [k[1] for k in ks])
        _combine(rn, rho, coefs, [k[2] for k in ks])
        wrap(xn)
        return xn, un, rn


def _combine(out, y0, coefs, ks):
    """out = y0 + sum_q coefs[q] ks[q], in the order q = 0, 1, ... (skipping zero coefficients)."""
    np.copyto(out, y0)
    for c, k in zip(coefs, ks):
        if c != 0.0:
            _axpy(out.reshape(-1), c, k.reshape(-1))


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
