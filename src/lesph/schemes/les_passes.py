"""Gather bodies shared by the delta-LES-SPH schemes (ql_delta_les, delta_les).

Two neighbour passes per right-hand side   [spec §2.7]:

pass 1 (per particle i, one loop over neighbours) accumulates
    B_i = sum_j x_ji (x) grad_i W_ij V_j,
    sum_j (rho_j - rho_i) grad_i W_ij V_j          (if the renormalised psi is used),
    sum_j (u_j - u_i) (x) grad_i W_ij V_j,
    S_i = sum_j [1 + R (W_ij/W(dx))^n] grad_i W_ij V_j   (if particles are shifted),
  then, still for particle i: L_i = B_i^-1, <grad rho>^L_i, G_i = (raw velocity gradient) L_i^T,
  ||D_i||, nu^T_i, nu^delta_i and du_i (eqs. 16, 20, 21, 23, 24);
pass 2 sums the continuity and momentum terms of eq. (18) and, when asked (BUDGET), the power
of every term in E_K + E_C (spec §9.1; the continuity term split into its u and du parts).

Compile-time flags select the terms, so one factory gives the full RHS or any single term.
"""

from __future__ import annotations

from collections import namedtuple
from functools import lru_cache

import numpy as np

from .. import kernels, operators
from ..backends import cpu
from ..physics.continuity import shifting_mass_flux_ij, velocity_divergence_ij
from ..physics.density_diffusion import les_density_diffusion_ij, psi_dot_gradW_ij
from ..physics.energy import term_power_i
from ..physics.momentum import (pi_ij, pressure_acceleration_ij, shifting_divergence_correction_ij,
                                shifting_momentum_ij, viscous_acceleration_ij)
from ..physics.operators import gradient_weight_ij, renormalisation_weight_ij
from ..physics.shifting import shifting_clamp_i, shifting_prefactor, shifting_weight_ij
from ..physics.turbulence import harmonic_mean_ij, smagorinsky_viscosity_i, strain_rate_norm_i
from ..config import Param
from ..physics.timestep import dt_viscous
from ..vec import vector_ops
from .base import Rates, Scheme

Pass1In = operators.inputs("Pass1In", "u rho V C_S C_delta ell Ma c0 U_max R_pst W_dx",
                           __name__)
Pass1Out = namedtuple("Pass1Out", "gL D_norm nu_t nu_delta du")
Pass2In = operators.inputs("Pass2In", "u du rho p V gL D_norm C_S C_delta ell rho0 nu K",
                           __name__)
Pass2Out = namedtuple("Pass2Out", "drho acc pw")

PASS2_TERMS = ("continuity", "shifting_flux", "diffusion", "pressure", "viscous", "turbulent",
               "shifting_momentum", "divergence_correction")
# columns of the per-particle power array pw: the terms, then the du part of the continuity
# term (-rho_i sum_j du_ji . grad_i W_ij V_j), which "continuity" includes in the rates
BUDGET_TERMS = PASS2_TERMS + ("continuity_shift",)


@lru_cache(maxsize=None)
def pass1_body(DIM, SHIFTING, RENORMALISED_PSI, N_PST=4):
    """N_PST: the exponent n of the shifting weight, a compile-time constant so that
    (W/W(dx))^n is a few multiplications in a vectorisable loop (not a pow() call)."""
    v = vector_ops(DIM)
    load, tup, store, zero, disp, dot, scale, axpy = (
        v.load, v.tup, v.store, v.zero, v.disp, v.dot, v.scale, v.axpy)
    mzero, outer_axpy, inverse, matvec, mmul_t = (v.mzero, v.outer_axpy, v.inverse, v.matvec,
                                                  v.mmul_t)
    W = kernels.wendland_c2_W
    F = kernels.wendland_c2_F

    @cpu.body(f"DIM={DIM},shifting={SHIFTING},renormalised_psi={RENORMALISED_PSI},n_pst={N_PST}")
    def body(i, P, O):
        x, nbr, u, rho, V = P.x, P.nbr, P.u, P.rho, P.V
        L, per = tup(P.L), tup(P.per)
        h, alpha, R2 = P.h, P.alpha, P.R2
        xi = load(x, i)
        ui = load(u, i)
        rho_i = rho[i]
        B = mzero()
        Gr = mzero()            # raw velocity gradient, Gr[a*DIM+b] = sum (u_j-u_i)_a gradW_b V
        grho = zero()
        S = zero()
        for k in range(P.nnbr[i]):
            j = nbr[i, k]
            x_ji = disp(xi, load(x, j), L, per)
            r2 = dot(x_ji, x_ji)
            if r2 >= R2:
                continue
            r = np.sqrt(r2)
            gradW = scale(-F(r, h, alpha), x_ji)
            V_j = V[j]
            B = outer_axpy(renormalisation_weight_ij(V_j), x_ji, gradW, B)
            Gr = outer_axpy(V_j, axpy(-1.0, ui, load(u, j)), gradW, Gr)
            if RENORMALISED_PSI:
                grho = axpy(gradient_weight_ij(rho_i, rho[j], V_j), gradW, grho)
            if SHIFTING:
                S = axpy(shifting_weight_ij(W(r, h, alpha), P.W_dx, P.R_pst, N_PST) * V_j,
                         gradW, S)
        Li = inverse(B, operators.DET_TINY)
        # renormalised velocity gradient G = Gr L^T, G[a,b] = sum_j (u_j-u_i)_a (L grad W)_b V_j
        Dn = strain_rate_norm_i(mmul_t(Gr, Li))
        O.D_norm[i] = Dn
        O.nu_t[i] = smagorinsky_viscosity_i(P.C_S, P.ell, Dn)
        O.nu_delta[i] = smagorinsky_viscosity_i(P.C_delta, P.ell, Dn)
        store(O.gL, i, matvec(Li, grho))
        if SHIFTING:
            du_hat = scale(shifting_prefactor(P.Ma, P.ell, P.c0), S)
            store(O.du, i, scale(shifting_clamp_i(np.sqrt(dot(du_hat, du_hat)), P.U_max), du_hat))

    return body


@lru_cache(maxsize=None)
def pass2_body(DIM, TRANSPORT, flags, BUDGET=False):
    """flags: booleans for PASS2_TERMS, in that order.  TRANSPORT: particles move with u + du.
    BUDGET: also write pw[i, q], the power of term BUDGET_TERMS[q] on particle i [spec §9.1]
    (side sums only: the rates are computed exactly as without it)."""
    (CONTINUITY, SHIFT_FLUX, DIFFUSION, PRESSURE, VISCOUS, TURBULENT, SHIFT_MOMENTUM,
     DIV_CORRECTION) = flags
    NB = len(BUDGET_TERMS)
    (Q_CONT, Q_FLUX, Q_DIFF, Q_PRES, Q_VISC, Q_TURB, Q_SMOM, Q_DIVC, Q_CSHIFT) = range(NB)
    v = vector_ops(DIM)
    load, tup, store, zero, disp, dot, scale, axpy = (
        v.load, v.tup, v.store, v.zero, v.disp, v.dot, v.scale, v.axpy)
    F = kernels.wendland_c2_F

    @cpu.body(f"DIM={DIM},transport={TRANSPORT},terms={flags},budget={BUDGET}")
    def body(i, P, O):
        x, nbr, u, du, rho, p, V, gL = P.x, P.nbr, P.u, P.du, P.rho, P.p, P.V, P.gL
        D_norm = P.D_norm
        L, per = tup(P.L), tup(P.per)
        h, alpha, R2 = P.h, P.alpha, P.R2
        xi = load(x, i)
        ui = load(u, i)
        dui = load(du, i) if TRANSPORT else zero()
        gLi = load(gL, i)
        rho_i = rho[i]
        p_i = p[i]
        drho = 0.0
        acc = zero()
        cu_i = 0.0               # coefficient of u_i collected from the du terms
        # budget sums over j: d rho_i/dt of the density terms, u_i . a_i of the momentum terms
        e_cont = e_cshift = e_flux = e_diff = 0.0
        k_pres = k_visc = k_turb = k_smom = k_divc = 0.0
        u2_i = dot(ui, ui)
        for k in range(P.nnbr[i]):
            j = nbr[i, k]
            x_ji = disp(xi, load(x, j), L, per)
            r2 = dot(x_ji, x_ji)
            if r2 >= R2 or r2 == 0.0:     # r = 0 (coincident particles): no direction, skip
                continue
            Fij = F(np.sqrt(r2), h, alpha)
            gradW = scale(-Fij, x_ji)
            V_j = V[j]
            uj = load(u, j)
            u_ji = axpy(-1.0, ui, uj)
            duj = load(du, j) if TRANSPORT else zero()
            if BUDGET:
                ug = dot(ui, gradW)
            if DIFFUSION or TURBULENT:
                # nu = (C ell)^2 ||D|| with one ell for all particles, so the harmonic mean of
                # nu_i, nu_j is (C ell)^2 times that of ||D||_i, ||D||_j (exactly, C = 0
                # included): one division and one gather serve alpha_ij and delta_ij
                D_ij = harmonic_mean_ij(D_norm[i], D_norm[j])
            if CONTINUITY:
                # transport velocity u + du   [Headway eq. 18, 1st term]
                v_ji = axpy(1.0, axpy(-1.0, dui, duj), u_ji) if TRANSPORT else u_ji
                d = velocity_divergence_ij(rho_i, dot(v_ji, gradW), V_j)
                drho += d
                if BUDGET:
                    d_u = velocity_divergence_ij(rho_i, dot(u_ji, gradW), V_j) if TRANSPORT \
                        else d
                    e_cont += d_u
                    e_cshift += d - d_u          # the du part (the term is linear in v_ji)
            if SHIFT_FLUX:
                d = shifting_mass_flux_ij(rho_i, rho[j], dot(dui, gradW), dot(duj, gradW), V_j)
                drho += d
                if BUDGET:
                    e_flux += d
            if DIFFUSION:
                psi = psi_dot_gradW_ij(rho_i, rho[j], dot(gLi, x_ji), dot(load(gL, j), x_ji),
                                       r2, -Fij * r2)
                d = les_density_diffusion_ij(smagorinsky_viscosity_i(P.C_delta, P.ell, D_ij), psi,
                                             V_j)
                drho += d
                if BUDGET:
                    e_diff += d
            c = 0.0
            if PRESSURE:
                cp = pressure_acceleration_ij(p_i, p[j], rho_i, V_j)
                c += cp
                if BUDGET:
                    k_pres += cp * ug
            a_ij = 0.0
            if VISCOUS:
                a_ij += P.nu
            if TURBULENT:
                nu_t_ij = smagorinsky_viscosity_i(P.C_S, P.ell, D_ij)
                a_ij += nu_t_ij
            if VISCOUS or TURBULENT:
                pi = pi_ij(dot(u_ji, x_ji), r2)
                c += viscous_acceleration_ij(a_ij, pi, P.rho0, rho_i, P.K, V_j)
                if BUDGET:
                    # the term is linear in alpha_ij = nu + nu^T_ij: split it by its share
                    cv1 = viscous_acceleration_ij(1.0, pi, P.rho0, rho_i, P.K, V_j) * ug
                    if VISCOUS:
                        k_visc += P.nu * cv1
                    if TURBULENT:
                        k_turb += nu_t_ij * cv1
            acc = axpy(c, gradW, acc)
            if SHIFT_MOMENTUM:
                c_j, c_i = shifting_momentum_ij(P.rho0, rho_i, dot(dui, gradW), dot(duj, gradW),
                                                V_j)
                acc = axpy(c_j, uj, acc)
                cu_i += c_i
                if BUDGET:
                    k_smom += c_j * dot(ui, uj) + c_i * u2_i
            if DIV_CORRECTION:
                cd = shifting_divergence_correction_ij(P.rho0, rho_i,
                                                       dot(axpy(-1.0, dui, duj), gradW), V_j)
                cu_i += cd
                if BUDGET:
                    k_divc += cd * u2_i
        O.drho[i] = drho
        store(O.acc, i, axpy(cu_i, ui, acc))
        if BUDGET:
            m_i = rho_i * V[i]
            w_i = V[i] * p_i / rho_i
            O.pw[i, Q_CONT] = term_power_i(m_i, 0.0, w_i, e_cont)
            O.pw[i, Q_FLUX] = term_power_i(m_i, 0.0, w_i, e_flux)
            O.pw[i, Q_DIFF] = term_power_i(m_i, 0.0, w_i, e_diff)
            O.pw[i, Q_PRES] = term_power_i(m_i, k_pres, w_i, 0.0)
            O.pw[i, Q_VISC] = term_power_i(m_i, k_visc, w_i, 0.0)
            O.pw[i, Q_TURB] = term_power_i(m_i, k_turb, w_i, 0.0)
            O.pw[i, Q_SMOM] = term_power_i(m_i, k_smom, w_i, 0.0)
            O.pw[i, Q_DIVC] = term_power_i(m_i, k_divc, w_i, 0.0)
            O.pw[i, Q_CSHIFT] = term_power_i(m_i, 0.0, w_i, e_cshift)

    return body


class LESPasses:
    """Runs pass 1 and pass 2 for a delta-LES scheme; owns the per-particle work arrays."""

    def __init__(self, dim, shifting: bool, renormalised_psi: bool, n_pst: int = 4):
        self.dim = dim
        self.n_pst = int(n_pst)
        self.shifting = shifting
        self.renormalised_psi = renormalised_psi
        self.n = None

    def _work(self, n, budget):
        if (n, budget) != self.n:
            d = self.dim
            self.n = (n, budget)
            self.p1 = Pass1Out(np.zeros((d, n)), np.empty(n), np.empty(n), np.empty(n),
                               np.zeros((d, n)))
            self.p2 = Pass2Out(np.empty(n), np.empty((d, n)),
                               np.empty((n if budget else 0, len(BUDGET_TERMS))))
        return self.p1, self.p2

    def run(self, geo, u, rho, p, V, consts1, consts2, terms, budget=False):
        n = u.shape[1]
        budget = bool(budget)
        o1, o2 = self._work(n, budget)
        cpu.launch(pass1_body(self.dim, self.shifting, self.renormalised_psi, self.n_pst), n,
                   Pass1In(*geo, u, rho, V, *consts1), o1)
        flags = tuple(t in terms for t in PASS2_TERMS)
        cpu.launch(pass2_body(self.dim, self.shifting, flags, budget), n,
                   Pass2In(*geo, u, o1.du, rho, p, V, o1.gL, o1.D_norm, *consts2), o2)
        return o1, o2


class DeltaLESBase(Scheme):
    """Common driver of the delta-LES-SPH schemes: EOS, the two passes, dt rule, fields.

    Subclasses set SHIFTING (quasi-Lagrangian: particles move with u + du), RENORMALISED_PSI
    (psi with the <grad rho>^L correction, eq. 19, or the Molteni-Colagrossi psi), PARAMS, TERMS.
    """

    SHIFTING = False
    RENORMALISED_PSI = True
    BUDGET_TERMS = BUDGET_TERMS

    def __init__(self, params, setup):
        super().__init__(params, setup)
        s = setup
        self.K = 2.0 * (s.dim + 2)                      # K = 2(d + 2)  [Headway eq. 18]
        self.ell = kernels.SUPPORT_Q * s.h              # ell = kernel radius R  [spec §0.3]
        self.passes = LESPasses(s.dim, self.SHIFTING, self.RENORMALISED_PSI,
                                params.get("n_pst", 4))
        self.last = None

    def rhs(self, x, u, rho, m, nlist, terms=None):
        s = self.setup
        terms = self.check_terms(terms)
        p, V = self.eos(rho, m)
        prm = self.params
        W_dx = kernels.wendland_c2_W(s.dx, s.h, kernels.alpha_d(s.dim, s.h))
        consts1 = (prm["C_S"], prm["C_delta"], self.ell, s.U / s.c0, s.c0, s.U,
                   prm.get("R_pst", 0.0), W_dx)
        consts2 = (prm["C_S"], prm["C_delta"], self.ell, s.rho0, s.nu, self.K)
        o1, o2 = self.passes.run(operators.geometry(x, nlist, s.h), u, rho, p, V, consts1,
                                 consts2, terms, self.budget)
        self.last = o1
        if self.SHIFTING:            # particles move with u + du  [Headway eq. 18]
            if getattr(self, "_dxdt", None) is None or self._dxdt.shape != u.shape:
                self._dxdt = np.empty_like(u)
            dxdt = np.add(u, o1.du, out=self._dxdt)
        else:
            dxdt = u
        return Rates(dxdt, o2.acc, o2.drho, self.term_powers(o2.pw))

    def eddy_viscosity_max(self):
        return float(self.last.nu_t.max())

    def extra_dt_limits(self, cfl):
        # the nu^delta diffusion limit  [spec §2.6, P]
        nu_d_max = float(self.last.nu_delta.max())
        return {"diffusion": dt_viscous(self.params["C_d"], self.setup.h, nu_d_max)} \
            if nu_d_max > 0 else {}

    def extra_fields(self):
        if self.last is None:
            return {}
        out = {"D_norm": self.last.D_norm.copy(), "nu_t": self.last.nu_t.copy(),
               "nu_delta": self.last.nu_delta.copy()}
        if self.SHIFTING:
            out["delta_u"] = self.last.du.copy()
        return out


LES_PARAMS = {
    "C_S": Param(float, 0.12, "Smagorinsky constant C_S of nu^T = (C_S ell)^2 ||D||  "
                 "[Headway eq. 16]", lo=0.0),
    "C_delta": Param(float, 1.5, "C_delta of nu^delta = (C_delta ell)^2 ||D||  [Headway eq. 21]",
                     lo=0.0),
    # 0.5, not the spec's provisional 0.125: RK4 blows up between C_d = 0.75 and 1.0 on the
    # decaying-turbulence case, so 0.5 keeps a 1.5x margin at a quarter of the steps
    # (validation/cfl, docs/numerics.md "Time integration")
    "C_d": Param(float, 0.5, "C_d in the diffusion limit dt = C_d h^2 / max nu^delta "
                 "[spec §2.6; value from validation/cfl]", lo=0.0, lo_open=True, hi=10.0),
}
