"""Explicit Runge-Kutta time stepping on the state (x, u, rho), independent of the scheme.

Butcher tableaux are class attributes (as in Dedalus).  ``step`` calls ``rhs(x, u, rho)`` once
per stage, where the stage state is y_s = y_n + dt sum_k a_sk k_k, then
y_{n+1} = y_n + dt sum_s b_s k_s.  Positions are wrapped into the periodic box after every stage
update (``wrap``).
"""

from __future__ import annotations



class RungeKutta:
    A: tuple = ()
    b: tuple = ()
    c: tuple = ()
    order = 0

    @property
    def stages(self) -> int:
        return len(self.b)

    def step(self, x, u, rho, dt, rhs, wrap, first_rates=None):
        """Advance (x, u, rho) by dt; returns the new arrays (inputs are not modified).

        ``rhs(x, u, rho, stage)`` returns a :class:`lesph.schemes.base.Rates`.  ``first_rates``
        lets the caller reuse a first-stage evaluation it already has (FSAL-like reuse for dt).
        """
        ks = []
        for s in range(self.stages):
            if s == 0:
                xs, us, rs = x, u, rho
                k = first_rates if first_rates is not None else rhs(xs, us, rs, 0)
            else:
                xs, us, rs = x.copy(), u.copy(), rho.copy()
                for q, a in enumerate(self.A[s]):
                    if a != 0.0:
                        kq = ks[q]
                        xs += (dt * a) * kq.dxdt
                        us += (dt * a) * kq.dudt
                        rs += (dt * a) * kq.drhodt
                wrap(xs)
                k = rhs(xs, us, rs, s)
            # copy: a scheme may hand back views of its own work arrays (e.g. u as dx/dt)
            ks.append(type(k)(k.dxdt.copy(), k.dudt.copy(), k.drhodt.copy()))
        xn, un, rn = x.copy(), u.copy(), rho.copy()
        for bs, k in zip(self.b, ks):
            xn += (dt * bs) * k.dxdt
            un += (dt * bs) * k.dudt
            rn += (dt * bs) * k.drhodt
        wrap(xn)
        return xn, un, rn


class RK4(RungeKutta):
    """Classical 4th-order Runge-Kutta [spec §2.5]."""

    A = ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0))
    b = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)
    c = (0.0, 0.5, 0.5, 1.0)
    order = 4


INTEGRATORS = {"rk4": RK4}
