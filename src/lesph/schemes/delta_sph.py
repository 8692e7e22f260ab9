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
from ..physics.momentum import pi_ij, pressure_acceleration_ij, viscous_acceleration_ij
from ..vec import vector_ops
from .base import Rates, Scheme

Pass2In = operators.inputs("Pass2In", "u rho p V gL rho0 c0 nu K delta", __name__)
Pass2Out = namedtuple("Pass2Out", "drho du")


@lru_cache(maxsize=None)
def pass2_body(DIM, CONTINUITY=True, DIFFUSION=True, PRESSURE=True, VISCOUS=True):
    """Gather body for d rho_i/dt and du_i/dt; the flags prune terms at compile time."""
    v = vector_ops(DIM)
    load, tup, store, zero, disp, dot, scale, axpy = (
        v.load, v.tup, v.store, v.zero, v.disp, v.dot, v.scale, v.axpy)
    F = kernels.wendland_c2_F

    @cpu.body(f"DIM={DIM},terms={(CONTINUITY, DIFFUSION, PRESSURE, VISCOUS)}")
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
            if CONTINUITY:
                drho += velocity_divergence_ij(rho_i, dot(u_ji, gradW), V_j)
            if DIFFUSION:
                psi = psi_dot_gradW_ij(rho_i, rho[j], dot(gLi, x_ji), dot(load(gL, j), x_ji),
                                       r2, -Fij * r2)
                drho += delta_sph_diffusion_ij(P.delta, h, P.c0, psi, V_j)
            c = 0.0
            if PRESSURE:
                c += pressure_acceleration_ij(p_i, p[j], rho_i, V_j)
            if VISCOUS:
                c += viscous_acceleration_ij(P.nu, pi_ij(dot(u_ji, x_ji), r2), P.rho0, rho_i,
                                             P.K, V_j)
            acc = axpy(c, gradW, acc)
        O.drho[i] = drho
        store(O.du, i, acc)

    return body


class DeltaSPH(Scheme):
    name = "delta_sph"
    PARAMS = {
        "delta": Param(float, 0.1, "delta-SPH diffusion coefficient delta [spec §4]", lo=0.0),
    }
    TERMS = ("continuity", "diffusion", "pressure", "viscous")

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
        out = Pass2Out(np.empty(n), np.empty((dim, n)))
        body = pass2_body(dim, *(t in terms for t in self.TERMS))
        cpu.launch(body, n, Pass2In(*geo, u, rho, p, V, gL, s.rho0, s.c0, s.nu, self.K,
                                    float(self.params["delta"])), out)
        return Rates(u, out.du, out.drho)
