"""SPS LES model of Dalrymple & Rogers 2006 in the lesph framework   [spec §6].

Continuity  d rho_i/dt = sum_j m_j u_ij . grad_i W_ij                (no density diffusion)
Momentum    du_i/dt    = -(1/rho_i) sum_j (p_j + p_i) grad_i W_ij V_j          (as the delta schemes)
                         + sum_j m_j 4 nu (x_ij . grad_i W_ij)/((rho_i + rho_j)(r^2 + eta^2)) u_ij
                         + sum_j m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . grad_i W_ij
tau_ab/rho = 2 nu_t S_ab - (2/3) nu_t S_gg delta_ab - (2/3) C_I Delta^2 |S|^2 delta_ab,
nu_t = (C_s Delta)^2 |S|, S from the plain (unrenormalised) difference gradient, C_s = 0.12,
C_I = 0.0066, Delta = dx/sqrt(2) in 2D, dx/sqrt(3) in 3D, eta^2 = 0.01 h^2.

Same EOS, c0, kernel and RK4 as the other schemes, so comparisons isolate the model.  Optional
Shepard density filter every ``shepard_every`` steps (0 = off, the default).
Passes: (1) velocity gradient -> tau/rho^2 per particle; (2) the rates.
"""

from __future__ import annotations

import math
from collections import namedtuple
from functools import lru_cache

import numpy as np

from .. import kernels, operators
from ..backends import cpu
from ..config import Param
from ..physics.energy import term_power_i
from ..physics.momentum import pressure_acceleration_ij
from ..physics.sps import (laminar_viscosity_lo_shao_ij, mass_flux_continuity_ij,
                           shepard_density_i, sps_eddy_viscosity_i, sps_stress_component_i)
from ..physics.turbulence import strain_rate_norm_i
from ..vec import vector_ops
from .base import Rates, Scheme

SPSPass1In = operators.inputs("SPSPass1In", "u rho V C_s C_I Delta", __name__)
SPSPass1Out = namedtuple("SPSPass1Out", "A nu_t S_norm")
SPSPass2In = operators.inputs("SPSPass2In", "u rho p V m A nu eta2", __name__)
SPSPass2Out = namedtuple("SPSPass2Out", "drho acc pw")
ShepardIn = operators.inputs("ShepardIn", "V m", __name__)
ShepardOut = namedtuple("ShepardOut", "rho")

TERMS = ("continuity", "pressure", "viscous", "sps")


@lru_cache(maxsize=None)
def pass1_body(DIM):
    v = vector_ops(DIM)
    load, tup, disp, dot, scale, axpy, mzero, outer_axpy = (
        v.load, v.tup, v.disp, v.dot, v.scale, v.axpy, v.mzero, v.outer_axpy)
    F = kernels.wendland_c2_F

    @cpu.body(f"DIM={DIM}")
    def body(i, P, O):
        x, nbr, u, V = P.x, P.nbr, P.u, P.V
        L, per = tup(P.L), tup(P.per)
        h, alpha, R2 = P.h, P.alpha, P.R2
        xi = load(x, i)
        ui = load(u, i)
        G = mzero()
        for k in range(P.nnbr[i]):
            j = nbr[i, k]
            x_ji = disp(xi, load(x, j), L, per)
            r2 = dot(x_ji, x_ji)
            if r2 >= R2:
                continue
            gradW = scale(-F(np.sqrt(r2), h, alpha), x_ji)
            G = outer_axpy(V[j], axpy(-1.0, ui, load(u, j)), gradW, G)
        S_norm = strain_rate_norm_i(G)
        nu_t = sps_eddy_viscosity_i(P.C_s, P.Delta, S_norm)
        trace = 0.0
        for a in range(DIM):
            trace += G[a * DIM + a]
        inv_rho = 1.0 / P.rho[i]
        for a in range(DIM):
            for b in range(DIM):
                S_ab = 0.5 * (G[a * DIM + b] + G[b * DIM + a])
                tau = sps_stress_component_i(S_ab, 1.0 if a == b else 0.0, trace, nu_t, P.C_I,
                                             P.Delta, S_norm)
                O.A[a * DIM + b, i] = tau * inv_rho       # tau_i / rho_i^2 (tau above is tau/rho)
        O.nu_t[i] = nu_t
        O.S_norm[i] = S_norm

    return body


@lru_cache(maxsize=None)
def pass2_body(DIM, CONTINUITY, PRESSURE, VISCOUS, SPS, BUDGET=False):
    """Rates of the SPS scheme; BUDGET: also pw[i, q], the power of TERMS[q] on particle i
    [spec §9.1]."""
    v = vector_ops(DIM)
    load, tup, store, zero, disp, dot, scale, axpy, mload, matvec = (
        v.load, v.tup, v.store, v.zero, v.disp, v.dot, v.scale, v.axpy, v.mload, v.matvec)
    F = kernels.wendland_c2_F

    Q_CONT, Q_PRES, Q_VISC, Q_SPS = range(len(TERMS))

    @cpu.body(f"DIM={DIM},terms={(CONTINUITY, PRESSURE, VISCOUS, SPS)},budget={BUDGET}")
    def body(i, P, O):
        x, nbr, u, rho, p, V, m, A = P.x, P.nbr, P.u, P.rho, P.p, P.V, P.m, P.A
        L, per = tup(P.L), tup(P.per)
        h, alpha, R2 = P.h, P.alpha, P.R2
        xi = load(x, i)
        ui = load(u, i)
        Ai = mload(A, i) if SPS else (0.0,)
        rho_i = rho[i]
        p_i = p[i]
        drho = 0.0
        acc = zero()
        e_cont = k_pres = k_visc = k_sps = 0.0        # budget sums (drho and u_i . a_i)
        for k in range(P.nnbr[i]):
            j = nbr[i, k]
            x_ji = disp(xi, load(x, j), L, per)
            r2 = dot(x_ji, x_ji)
            if r2 >= R2 or r2 == 0.0:
                continue
            Fij = F(np.sqrt(r2), h, alpha)
            gradW = scale(-Fij, x_ji)
            u_ij = axpy(-1.0, load(u, j), ui)
            if CONTINUITY:
                d = mass_flux_continuity_ij(m[j], dot(u_ij, gradW))
                drho += d
                if BUDGET:
                    e_cont += d
            if PRESSURE:
                cp = pressure_acceleration_ij(p_i, p[j], rho_i, V[j])
                acc = axpy(cp, gradW, acc)
                if BUDGET:
                    k_pres += cp * dot(ui, gradW)
            if VISCOUS:
                # x_ij . grad_i W_ij = F r^2
                cv = laminar_viscosity_lo_shao_ij(P.nu, m[j], rho_i, rho[j], Fij * r2, r2, P.eta2)
                acc = axpy(cv, u_ij, acc)
                if BUDGET:
                    k_visc += cv * dot(ui, u_ij)
            if SPS:
                # m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . grad_i W_ij   [spec §6.2]
                Aj = mload(A, j)
                t_ij = axpy(1.0, matvec(Ai, gradW), matvec(Aj, gradW))
                acc = axpy(m[j], t_ij, acc)
                if BUDGET:
                    k_sps += m[j] * dot(ui, t_ij)
        O.drho[i] = drho
        store(O.acc, i, acc)
        if BUDGET:
            w_i = V[i] * p_i / rho_i
            O.pw[i, Q_CONT] = term_power_i(m[i], 0.0, w_i, e_cont)
            O.pw[i, Q_PRES] = term_power_i(m[i], k_pres, w_i, 0.0)
            O.pw[i, Q_VISC] = term_power_i(m[i], k_visc, w_i, 0.0)
            O.pw[i, Q_SPS] = term_power_i(m[i], k_sps, w_i, 0.0)

    return body


@lru_cache(maxsize=None)
def shepard_body(DIM):
    v = vector_ops(DIM)
    load, tup, disp, dot = v.load, v.tup, v.disp, v.dot
    W = kernels.wendland_c2_W

    @cpu.body(f"DIM={DIM}")
    def body(i, P, O):
        x, nbr, V, m = P.x, P.nbr, P.V, P.m
        L, per = tup(P.L), tup(P.per)
        h, alpha, R2 = P.h, P.alpha, P.R2
        xi = load(x, i)
        w0 = W(0.0, h, alpha)
        smw = m[i] * w0
        svw = V[i] * w0
        for k in range(P.nnbr[i]):
            j = nbr[i, k]
            x_ji = disp(xi, load(x, j), L, per)
            r2 = dot(x_ji, x_ji)
            if r2 >= R2:
                continue
            w = W(np.sqrt(r2), h, alpha)
            smw += m[j] * w
            svw += V[j] * w
        O.rho[i] = shepard_density_i(smw, svw)

    return body


class SPS(Scheme):
    name = "sps"
    PARAMS = {
        "C_s": Param(float, 0.12, "Smagorinsky constant C_s  [spec §6.1]", lo=0.0),
        "C_I": Param(float, 0.0066, "isotropic constant C_I  [spec §6.1]", lo=0.0),
        "shepard_every": Param(int, 0, "Shepard density filter every N steps (0 = off)  "
                               "[spec §6.3]", lo=0),
    }
    TERMS = TERMS
    BUDGET_TERMS = TERMS

    def __init__(self, params, setup):
        super().__init__(params, setup)
        d = setup.dim
        self.Delta = setup.dx / math.sqrt(d)          # dx/sqrt(2) in 2D, dx/sqrt(3) in 3D
        self.eta2 = 0.01 * setup.h * setup.h
        self.last = None
        self.n = -1

    def _work(self, n):
        if self.n != (n, self.budget):
            d = self.setup.dim
            self.n = (n, self.budget)
            self._o1 = SPSPass1Out(np.empty((d * d, n)), np.empty(n), np.empty(n))
            self._o2 = SPSPass2Out(np.empty(n), np.empty((d, n)),
                                   np.empty((n if self.budget else 0, len(TERMS))))
        return self._o1, self._o2

    def rhs(self, x, u, rho, m, nlist, terms=None):
        s = self.setup
        terms = self.check_terms(terms)
        dim, n = x.shape
        p, V = self.eos(rho, m)
        geo = operators.geometry(x, nlist, s.h)
        prm = self.params
        o1, o2 = self._work(n)
        cpu.launch(pass1_body(dim), n, SPSPass1In(*geo, u, rho, V, prm["C_s"], prm["C_I"],
                                                  self.Delta), o1)
        cpu.launch(pass2_body(dim, *(t in terms for t in self.TERMS), BUDGET=self.budget), n,
                   SPSPass2In(*geo, u, rho, p, V, m, o1.A, s.nu, self.eta2), o2)
        self.last = o1
        return Rates(u, o2.acc, o2.drho, self.term_powers(o2.pw))

    def eddy_viscosity_max(self):
        return float(self.last.nu_t.max())

    def filters_now(self, step):
        N = self.params["shepard_every"]
        return bool(N) and step % N == 0

    def after_step(self, sim) -> None:
        """Shepard filter every ``shepard_every`` steps (on the step-end state)."""
        if self.filters_now(sim.step_count):
            st = sim.state
            if not sim.nlist.valid(st.x):
                sim.nlist.build(st.x)
            _, V = self.eos(st.rho, st.m)
            out = ShepardOut(np.empty(st.n))
            cpu.launch(shepard_body(st.dim), st.n,
                       ShepardIn(*operators.geometry(st.x, sim.nlist, self.setup.h), V, st.m),
                       out)
            st.rho = out.rho

    def extra_fields(self):
        if self.last is None:
            return {}
        return {"nu_t": self.last.nu_t.copy(), "S_norm": self.last.S_norm.copy()}
