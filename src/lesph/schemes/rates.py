"""The rates pass of the delta-SPH family: continuity and momentum of delta-SPH, delta-LES-SPH and
the quasi-Lagrangian delta-LES-SPH, in one pair loop   [docs/physics.md §2.1, §3, §4;
Headway eq. 18].

    d rho_i/dt = - rho_i sum_j [(u_j + du_j) - (u_i + du_i)] . grad_i W_ij V_j     continuity
                 + sum_j (rho_j du_j + rho_i du_i) . grad_i W_ij V_j                shifting_flux
                 + sum_j delta_ij psi_ij . grad_i W_ij V_j                          diffusion
    du_i/dt    = - (1/rho_i) sum_j (p_j + p_i) grad_i W_ij V_j                      pressure
                 + (rho0/rho_i) K sum_j alpha_ij pi_ij grad_i W_ij V_j              viscous, turbulent
                   or (rho0/rho_i) 2 sum_j alpha_ij u_ji (x_ji . grad_i W_ij)/r^2 V_j    (Morris)
                 + (rho0/rho_i) sum_j [u_j (du_j . grad_i W_ij) + u_i (du_i . grad_i W_ij)] V_j
                                                                                    shifting_momentum
                 - (rho0/rho_i) u_i sum_j (du_j - du_i) . grad_i W_ij V_j          divergence_correction

with alpha_ij = nu [viscous] + harmonic mean of nu^T [turbulent].  The schemes differ only in
compile-time options of the same body:

* ``TRANSPORT``: particles move with u + du (quasi-Lagrangian; the du terms need it);
* ``PSI_CORRECTED``: psi_ij with the renormalised density gradients (eq. 19) or the
  Molteni-Colagrossi psi (delta-LES-SPH of Di Mascio et al. 2017);
* ``CONSTANT_DELTA``: delta_ij = 2 delta h c0 (delta-SPH) instead of the harmonic mean of
  nu^delta = (C_delta ell)^2 ||D||;
* ``MORRIS_VISC``, ``MORRIS_EDDY``: the viscous (nu) and the turbulent (nu^T) part of alpha_ij
  act through Morris's operator instead of Monaghan-Gingold's (the schemes'
  ``viscous_operator`` and ``eddy_operator``, docs/physics.md §2.7).

With the energy budget on, the same loop sums the power of every term on particle i
(:func:`lesph.physics.energy.term_power_i`): continuity split into its u part and its du part
(``continuity_shift``), each momentum term's u_i . a_i.
"""

from __future__ import annotations

from functools import lru_cache

from ..config import Param
from ..gather import inline, pair_gather
from ..kernels import x_ji_dot_gradW
from ..operators import sph_operators
from ..physics.continuity import shifting_mass_flux_ij, velocity_divergence_ij
from ..physics.density_diffusion import (density_diffusion_ij, hydrostatic_density_difference_ji,
                                         psi_dot_gradW_ij)
from ..particles import WALL
from ..physics.energy import term_power_i
from ..physics.momentum import (pi_ij, pressure_acceleration_ij, shifting_divergence_correction_ij,
                                shifting_momentum_ij, viscous_acceleration_ij,
                                viscous_acceleration_morris_ij)
from ..physics.turbulence import harmonic_mean_ij, smagorinsky_viscosity
from ..vec import vector_ops
from .stages import weighted_inputs

TERMS = ("continuity", "shifting_flux", "diffusion", "pressure", "viscous", "turbulent",
         "shifting_momentum", "divergence_correction")
# budget columns the pass can fill: the terms, then the du part of the continuity term
# (-rho_i sum_j du_ji . grad_i W_ij V_j), which "continuity" includes in the rates
BUDGET_COLUMNS = TERMS + ("continuity_shift",)
# the viscous operators of the delta-SPH family, the seed's first
OPERATORS = ("monaghan_gingold", "morris")


def operator_param(of: str) -> Param:
    """The scheme parameter that chooses the operator of the ``of`` part of alpha_ij."""
    return Param(str, OPERATORS[0], f"the operator of the {of} term: monaghan_gingold (the "
                 "seed's, K = 2(d + 2): Laplacian u + 2 grad div u, conserves angular "
                 "momentum; 4 % weak on a lattice-aligned shear at h = 2 dx) or morris "
                 "(Laplacian u, within 0.1 % on the lattice; linear momentum only)  "
                 "[docs/physics.md §2.7]", choices=OPERATORS)


def budget_columns(budget_terms) -> tuple[int, ...]:
    """For each of BUDGET_COLUMNS its column in a scheme's power array, or -1."""
    return tuple(budget_terms.index(t) if t in budget_terms else -1 for t in BUDGET_COLUMNS)


@lru_cache(maxsize=None)
def rates_body(DIM, terms, TRANSPORT, PSI_CORRECTED, CONSTANT_DELTA, BUDGET=False,
               columns=(), SELECT=False, HYDROSTATIC=False, WALLS=False, SGS_NU=False,
               MORRIS_VISC=False, MORRIS_EDDY=False):
    """The rates body of ``terms`` (a subset of TERMS).  ``columns``: where each of
    BUDGET_COLUMNS goes in the power array pw (budget_columns of the scheme's BUDGET_TERMS).
    SELECT: every term is also multiplied by its run-time weight ``w_<term>`` (1 or 0), so that
    one compiled body gives any subset of ``terms`` (the term-by-term evaluations of the tests);
    without it the weights are the constant 1, folded away, and the selection is compile-time.
    HYDROSTATIC: the Molteni-Colagrossi psi (PSI_CORRECTED False) less the hydrostatic density
    difference of the body force g (a case with walls).  WALLS: at a fluid-wall pair the
    corrected psi takes the fluid particle's <grad rho>^L_i for both ends (docs/physics.md
    §11.3): a wall particle's own gradient reaches wall particles out of the fluid's reach, whose
    extrapolated state is undefined; and the continuity term takes a wall neighbour's
    ``u_div`` (its normal velocity mirrored, its tangential one 0 on a resting wall and the
    fluid's Shepard mean along a sliding one; docs/physics.md §11.1).  SGS_NU: the turbulent
    term's alpha_ij is the harmonic mean of nu^T_i, nu^T_j (input nu_t, a subgrid model other
    than Smagorinsky's, docs/physics.md §2.6) instead of (C_S ell)^2 times that of ||D||.
    MORRIS_VISC, MORRIS_EDDY: Morris's operator for the nu, the nu^T part of alpha_ij.

    Inputs: geometry, u, rho, p, V, rho0, nu, K, the weights; du (TRANSPORT); gL
    (PSI_CORRECTED); D_norm, C_S, C_delta, ell (LES terms); nu_t (SGS_NU); delta_ij
    (CONSTANT_DELTA: its constant value).  Outputs: drho, acc, pw."""
    (CONTINUITY, SHIFT_FLUX, DIFFUSION, PRESSURE, VISCOUS, TURBULENT, SHIFT_MOMENTUM,
     DIV_CORRECTION) = (t in terms for t in TERMS)
    (Q_CONT, Q_FLUX, Q_DIFF, Q_PRES, Q_VISC, Q_TURB, Q_SMOM, Q_DIVC, Q_CSHIFT) = (
        columns if BUDGET else (-1,) * len(BUDGET_COLUMNS))
    LES_D = (DIFFUSION and not CONSTANT_DELTA) or TURBULENT     # needs the pair's ||D||
    # which operators the viscous and turbulent terms need
    MG = (VISCOUS and not MORRIS_VISC) or (TURBULENT and not MORRIS_EDDY)
    MORRIS = (VISCOUS and MORRIS_VISC) or (TURBULENT and MORRIS_EDDY)
    v = vector_ops(DIM)
    op = sph_operators(DIM)
    load, store, zero, dot, axpy = v.load, v.store, v.zero, v.dot, v.axpy

    @inline
    def init(i, P):
        u_i = load(P.u, i)
        du_i = load(P.du, i) if TRANSPORT else zero()
        gL_i = load(P.gL, i) if PSI_CORRECTED else zero()
        D_i = P.D_norm[i] if LES_D else 0.0
        # the pair's nu^T from the particles' own (a subgrid model) or from ||D|| (Smagorinsky)
        T_i = P.nu_t[i] if SGS_NU else D_i
        c = (u_i, du_i, gL_i, P.rho[i], P.p[i], D_i, dot(u_i, u_i), T_i)
        # drho, acc, the coefficient of u_i from the du terms, then the budget sums over j:
        # d rho_i/dt of the density terms and u_i . a_i of the momentum terms
        acc = (0.0, zero(), 0.0, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0, 0.0))
        return c, acc

    @inline
    def pair(c, acc, j, x_ji, r2, r, F, P):
        u_i, du_i, gL_i, rho_i, p_i, D_i, u2_i, T_i = c
        drho, a, cu_i, e, k = acc
        e_cont, e_cshift, e_flux, e_diff = e
        k_pres, k_visc, k_turb, k_smom, k_divc = k
        if SELECT:
            w_cont, w_flux, w_diff, w_pres, w_visc, w_turb, w_smom, w_divc = (
                P.w_continuity, P.w_shifting_flux, P.w_diffusion, P.w_pressure, P.w_viscous,
                P.w_turbulent, P.w_shifting_momentum, P.w_divergence_correction)
        else:
            w_cont = w_flux = w_diff = w_pres = w_visc = w_turb = w_smom = w_divc = 1.0
        gradW = op.grad_W(F, x_ji)
        V_j = P.V[j]
        u_j = load(P.u, j)
        u_ji = axpy(-1.0, u_i, u_j)
        # the velocity difference the divergence sees: a wall's u_div (WALLS)
        uc_ji = axpy(-1.0, u_i, load(P.u_div, j)) if WALLS and P.kind[j] == WALL else u_ji
        du_j = load(P.du, j) if TRANSPORT else zero()
        ug = dot(u_i, gradW)
        if LES_D:
            # nu = (C ell)^2 ||D|| with one ell for all particles, so the harmonic mean of
            # nu_i, nu_j is (C ell)^2 times that of ||D||_i, ||D||_j (exactly, C = 0
            # included): one division and one gather serve alpha_ij and delta_ij
            D_ij = harmonic_mean_ij(D_i, P.D_norm[j])
        if CONTINUITY:
            # transport velocity u + du   [Headway eq. 18, 1st term]
            v_ji = axpy(1.0, axpy(-1.0, du_i, du_j), uc_ji) if TRANSPORT else uc_ji
            d = w_cont * velocity_divergence_ij(rho_i, dot(v_ji, gradW), V_j)
            drho += d
            d_u = w_cont * velocity_divergence_ij(rho_i, dot(uc_ji, gradW), V_j) if TRANSPORT \
                else d
            e_cont += d_u
            e_cshift += d - d_u          # the du part (the term is linear in v_ji)
        if SHIFT_FLUX:
            d = w_flux * shifting_mass_flux_ij(rho_i, P.rho[j], dot(du_i, gradW), dot(du_j, gradW),
                                               V_j)
            drho += d
            e_flux += d
        if DIFFUSION:
            gL_j = (gL_i if WALLS and P.kind[j] == WALL else load(P.gL, j)) if PSI_CORRECTED \
                else zero()
            drho_H = hydrostatic_density_difference_ji(P.rho0, P.c0, dot(v.tup(P.g), x_ji)) \
                if HYDROSTATIC else 0.0
            psi = psi_dot_gradW_ij(rho_i, P.rho[j], dot(gL_i, x_ji), dot(gL_j, x_ji), drho_H, r2,
                                   x_ji_dot_gradW(F, r2))
            delta_ij = P.delta_ij if CONSTANT_DELTA else \
                smagorinsky_viscosity(P.C_delta, P.ell, D_ij)
            d = w_diff * density_diffusion_ij(delta_ij, psi, V_j)
            drho += d
            e_diff += d
        cg = 0.0
        if PRESSURE:
            cp = w_pres * pressure_acceleration_ij(p_i, P.p[j], rho_i, V_j)
            cg += cp
            k_pres += cp * ug
        if VISCOUS or TURBULENT:
            if TURBULENT:
                nu_t_ij = w_turb * (harmonic_mean_ij(T_i, P.nu_t[j]) if SGS_NU
                                    else smagorinsky_viscosity(P.C_S, P.ell, D_ij))
            else:
                nu_t_ij = 0.0
            nu_ij = w_visc * P.nu if VISCOUS else 0.0
            # each term is linear in its part of alpha_ij = nu + nu^T_ij: the power of each
            # part is its share of the power at alpha = 1 of its operator
            cv1 = cm1 = 0.0
            if MG:
                a_ij = (0.0 if MORRIS_VISC else nu_ij) + (0.0 if MORRIS_EDDY else nu_t_ij)
                pi = pi_ij(dot(u_ji, x_ji), r2)
                cg += viscous_acceleration_ij(a_ij, pi, P.rho0, rho_i, P.K, V_j)
                cv1 = viscous_acceleration_ij(1.0, pi, P.rho0, rho_i, P.K, V_j) * ug
            if MORRIS:
                a_ij = (nu_ij if MORRIS_VISC else 0.0) + (nu_t_ij if MORRIS_EDDY else 0.0)
                cm = viscous_acceleration_morris_ij(1.0, P.rho0, rho_i, x_ji_dot_gradW(F, r2),
                                                    r2, V_j)
                a = axpy(a_ij * cm, u_ji, a)
                cm1 = cm * dot(u_i, u_ji)
            if VISCOUS:
                k_visc += nu_ij * (cm1 if MORRIS_VISC else cv1)
            k_turb += nu_t_ij * (cm1 if MORRIS_EDDY else cv1)
        a = axpy(cg, gradW, a)
        if SHIFT_MOMENTUM:
            c_j, c_i = shifting_momentum_ij(P.rho0, rho_i, dot(du_i, gradW), dot(du_j, gradW),
                                            w_smom * V_j)
            a = axpy(c_j, u_j, a)
            cu_i += c_i
            k_smom += c_j * dot(u_i, u_j) + c_i * u2_i
        if DIV_CORRECTION:
            cd = w_divc * shifting_divergence_correction_ij(P.rho0, rho_i,
                                                            dot(axpy(-1.0, du_i, du_j), gradW),
                                                            V_j)
            cu_i += cd
            k_divc += cd * u2_i
        return (drho, a, cu_i, (e_cont, e_cshift, e_flux, e_diff),
                (k_pres, k_visc, k_turb, k_smom, k_divc))

    @inline
    def finish(i, c, acc, P, O):
        u_i, du_i, gL_i, rho_i, p_i, D_i, u2_i, T_i = c
        drho, a, cu_i, e, k = acc
        e_cont, e_cshift, e_flux, e_diff = e
        k_pres, k_visc, k_turb, k_smom, k_divc = k
        O.drho[i] = drho
        store(O.acc, i, axpy(cu_i, u_i, a))
        if BUDGET:
            m_i = rho_i * P.V[i]
            w_i = P.V[i] * p_i / rho_i
            if Q_CONT >= 0:
                O.pw[i, Q_CONT] = term_power_i(m_i, 0.0, w_i, e_cont)
            if Q_FLUX >= 0:
                O.pw[i, Q_FLUX] = term_power_i(m_i, 0.0, w_i, e_flux)
            if Q_DIFF >= 0:
                O.pw[i, Q_DIFF] = term_power_i(m_i, 0.0, w_i, e_diff)
            if Q_PRES >= 0:
                O.pw[i, Q_PRES] = term_power_i(m_i, k_pres, w_i, 0.0)
            if Q_VISC >= 0:
                O.pw[i, Q_VISC] = term_power_i(m_i, k_visc, w_i, 0.0)
            if Q_TURB >= 0:
                O.pw[i, Q_TURB] = term_power_i(m_i, k_turb, w_i, 0.0)
            if Q_SMOM >= 0:
                O.pw[i, Q_SMOM] = term_power_i(m_i, k_smom, w_i, 0.0)
            if Q_DIVC >= 0:
                O.pw[i, Q_DIVC] = term_power_i(m_i, k_divc, w_i, 0.0)
            if Q_CSHIFT >= 0:
                O.pw[i, Q_CSHIFT] = term_power_i(m_i, 0.0, w_i, e_cshift)

    opts = (f"terms={tuple(sorted(terms))},transport={TRANSPORT},psi_corrected={PSI_CORRECTED},"
            f"constant_delta={CONSTANT_DELTA},budget={BUDGET},columns={columns},select={SELECT},"
            f"hydrostatic={HYDROSTATIC},walls={WALLS}" + (",sgs_nu=True" if SGS_NU else "")
            + (f",morris={MORRIS_VISC},{MORRIS_EDDY}" if MORRIS_VISC or MORRIS_EDDY else ""))
    return pair_gather(v, init, pair, finish, "schemes.rates", f"DIM={DIM},{opts}",
                       coincident=False)


def for_scheme(scheme, terms, TRANSPORT, PSI_CORRECTED, CONSTANT_DELTA):
    """The rates body of a scheme for a term selection (:meth:`Scheme.compiled`)."""
    compiled, select = scheme.compiled(terms)
    return rates_body(scheme.dim, compiled, TRANSPORT, PSI_CORRECTED, CONSTANT_DELTA,
                      scheme.budget, budget_columns(scheme.BUDGET_TERMS), select,
                      scheme.setup.walls and not PSI_CORRECTED, scheme.setup.walls,
                      scheme.params.get("sgs_model", "smagorinsky") != "smagorinsky",
                      scheme.params.get("viscous_operator") == "morris",
                      scheme.params.get("eddy_operator") == "morris")


def rates_inputs(name: str, fields: str, module: str):
    """The input type of a rates pass: the geometry, ``fields``, the body force g, c0 and the
    term weights; ``kind`` (walls)."""
    return weighted_inputs(name, fields + " kind u_div g c0", module, TERMS)
