"""delta-SPH: linear EOS, delta-SPH density diffusion, symmetric pressure, Monaghan-Gingold viscosity.

Continuity  d rho_i/dt = -rho_i sum_j u_ji . grad_i W_ij V_j
                         + delta h c0 sum_j psi^dSPH_ij . grad_i W_ij V_j     [spec §4]
Momentum    du_i/dt    = -(1/rho_i) sum_j (p_j + p_i) grad_i W_ij V_j
                         + (rho0/rho_i) K nu sum_j pi_ij grad_i W_ij V_j     [Headway eq. 18, nu_T = 0]
Kinematics  dx_i/dt    = u_i,   p_i = c0^2 (rho_i - rho0)

Passes per right-hand side:
  1. <grad rho>^L_i (renormalised density gradient, needs B_i) — :func:`lesph.operators.gradient_body`
  2. d rho_i/dt and du_i/dt — :func:`pass2_body`, built for a compile-time mask of TERMS.
"""

from __future__ import annotations

from collections import namedtuple
from functools import lru_cache

import numpy as np

from .. import kernels, operators
from ..backends import cpu
from ..config import Param
from ..physics.continuity import velocity_divergence_ij
from ..physics.density_diffusion import delta_sph_diffusion_ij, psi_dot_gradW_ij
from ..physics.energy import term_power_i
from ..physics.momentum import pi_ij, pressure_acceleration_ij, viscous_acceleration_ij
from ..vec import vector_ops
from .base import Rates, Scheme

Pass2In = operators.inputs("Pass2In", "u rho p V gL rho0 c0 nu K delta", __name__)
Pass2Out = namedtuple("Pass2Out", "drho du pw")
TERMS = ("continuity", "diffusion", "pressure", "viscous")


@lru_cache(maxsize=None)
def pass2_body(DIM, CONTINUITY=True, DIFFUSION=True, PRESSURE=True, VISCOUS=True, BUDGET=False):
    """Gather body for d rho_i/dt and du_i/dt; the flags prune terms at compile time.
    BUDGET: also pw[i, q], the power of TERMS[q] on particle i [spec §9.1]."""
    v = vector_ops(DIM)
    load, tup, store, zero, disp, dot, scale, axpy = (
        v.load, v.tup, v.store, v.zero, v.disp, v.dot, v.scale, v.axpy)
    F = kernels.wendland_c2_F

    Q_CONT, Q_DIFF, Q_PRES, Q_VISC = range(len(TERMS))

    @cpu.body(f"DIM={DIM},terms={(CONTINUITY, DIFFUSION, PRESSURE, VISCOUS)},budget={BUDGET}")
    def body(i, P, O):
        x, nbr, u, rho, p, V, gL = P.x, P.nbr, P.u, P.rho, P.p, P.V, P.gL
        L, per = tup(P.L), tup(P.per)
        h, alpha, R2 = P.h, P.alpha, P.R2
        xi = load(x, i)
        ui = load(u, i)
        gLi = load(gL, i)
        rho_i = rho[i]
        p_i = p[i]
        drho = 0.0
        acc = zero()
        e_cont = e_diff = k_pres = k_visc = 0.0      # budget sums (drho and u_i . a_i)
        for k in range(P.nnbr[i]):
            j = nbr[i, k]
            x_ji = disp(xi, load(x, j), L, per)
            r2 = dot(x_ji, x_ji)
            if r2 >= R2 or r2 == 0.0:     # r = 0 (coincident particles): no direction, skip
                continue
            Fij = F(np.sqrt(r2), h, alpha)
            gradW = scale(-Fij, x_ji)          # grad_i W_ij = F x_ij, points towards j
            V_j = V[j]
            u_ji = axpy(-1.0, ui, load(u, j))
            if BUDGET:
                ug = dot(ui, gradW)
            if CONTINUITY:
                d = velocity_divergence_ij(rho_i, dot(u_ji, gradW), V_j)
                drho += d
                if BUDGET:
                    e_cont += d
            if DIFFUSION:
                psi = psi_dot_gradW_ij(rho_i, rho[j], dot(gLi, x_ji), dot(load(gL, j), x_ji),
                                       r2, -Fij * r2)
                d = delta_sph_diffusion_ij(P.delta, h, P.c0, psi, V_j)
                drho += d
                if BUDGET:
                    e_diff += d
            c = 0.0
            if PRESSURE:
                cp = pressure_acceleration_ij(p_i, p[j], rho_i, V_j)
                c += cp
                if BUDGET:
                    k_pres += cp * ug
            if VISCOUS:
                cv = viscous_acceleration_ij(P.nu, pi_ij(dot(u_ji, x_ji), r2), P.rho0, rho_i,
                                             P.K, V_j)
                c += cv
                if BUDGET:
                    k_visc += cv * ug
            acc = axpy(c, gradW, acc)
        O.drho[i] = drho
        store(O.du, i, acc)
        if BUDGET:
            m_i = rho_i * V[i]
            w_i = V[i] * p_i / rho_i
            O.pw[i, Q_CONT] = term_power_i(m_i, 0.0, w_i, e_cont)
            O.pw[i, Q_DIFF] = term_power_i(m_i, 0.0, w_i, e_diff)
            O.pw[i, Q_PRES] = term_power_i(m_i, k_pres, w_i, 0.0)
            O.pw[i, Q_VISC] = term_power_i(m_i, k_visc, w_i, 0.0)

    return body


class DeltaSPH(Scheme):
    name = "delta_sph"
    PARAMS = {
        "delta": Param(float, 0.1, "delta-SPH diffusion coefficient delta [spec §4]", lo=0.0),
    }
    TERMS = TERMS
    BUDGET_TERMS = TERMS

    def __init__(self, params, setup):
        super().__init__(params, setup)
        self.K = 2.0 * (setup.dim + 2)          # K = 2(d + 2)  [Headway eq. 18]

    def rhs(self, x, u, rho, m, nlist, terms=None):
        s = self.setup
        terms = self.check_terms(terms)
        dim, n = x.shape
        p, V = self.eos(rho, m)
        geo = operators.geometry(x, nlist, s.h)
        if "diffusion" in terms:
            gL = operators.GradientOut(np.empty((dim, n)))
            cpu.launch(operators.gradient_body(dim), n, operators.GradientIn(*geo, V, rho), gL)
            gL = gL.grad
        else:
            gL = np.zeros((dim, n))
        out = Pass2Out(np.empty(n), np.empty((dim, n)),
                       np.empty((n if self.budget else 0, len(TERMS))))
        body = pass2_body(dim, *(t in terms for t in self.TERMS), BUDGET=self.budget)
        cpu.launch(body, n, Pass2In(*geo, u, rho, p, V, gL, s.rho0, s.c0, s.nu, self.K,
                                    float(self.params["delta"])), out)
        return Rates(u, out.du, out.drho, self.term_powers(out.pw))
