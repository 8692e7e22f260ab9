"""Solid walls and body forces in every scheme: a scheme's stage list completed by three passes
[docs/physics.md §11].

A case with walls has fixed *wall particles* (kind :data:`lesph.particles.WALL`, layers at least
one kernel radius thick) among its fluid particles.  Every pass of the scheme runs over both and
sums over both as neighbours, as for a periodic case; :func:`complete` inserts what walls need
into the scheme's own stage list, so that the schemes, the backends and the MPI halo see
ordinary passes:

1. ``wall_state`` (after ``eos``, replaces u, rho, p, V, u_div): on each wall particle, the
   pressure and the no-slip velocity extrapolated from its fluid neighbours (Adami, Hu & Adams
   2012; :mod:`lesph.physics.walls`), the density and volume of that pressure, and the
   velocity the continuity term sees (mirrored normal components, those in the range of the
   particle's normal projector N; tangential ones 0 on a resting wall and the fluid's mean
   along a sliding one); fluid values are copied.  Every
   later pass (gradients, renormalisation, ||D||, the LES viscosities, density diffusion,
   pressure and viscous terms) then sees the wall's values at fluid-wall pairs.
2. ``wall_still`` (after the pass that computes the shifting velocity du, replaces du and
   dx/dt): zero on walls, which never move (quasi-Lagrangian scheme only).  With a free
   surface, the passes of :mod:`lesph.schemes.free_surface` come first (the detection of the
   surface and the boundary correction of du).
3. ``fluid_rates`` (last): the rates the integrator takes, dx/dt, du/dt + g and drho/dt on fluid
   particles and zero on walls; with the budget, the power of each term on fluid particles only
   and of the body force, P_g = sum_f m_f u_f . g (the term ``body_force``).  The scheme's power
   reduction moves to this pass.

The wall state is recomputed at every right-hand side, so a wall sees the fluid of that
Runge-Kutta stage.  Moving walls slide in their own plane: their u is the prescribed velocity
and their positions stay where the case put them (the lid of a cavity).
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

from ..gather import POWER, SCALAR, VECTOR, body, inline, inputs, outputs, pair_gather
from ..kernels import wendland_c2_W
from ..particles import FLUID, WALL
from ..physics.energy import term_power_i
from ..physics.eos import density_linear_i, particle_volume_i
from ..physics.walls import (rigid_body_acceleration_i, rigid_body_velocity_i,
                             wall_free_slip_velocity_i, wall_noslip_velocity_i,
                             wall_pressure_i, wall_split_velocity_i, wall_tangential_velocity_i)
from ..vec import vector_ops
from . import free_surface as free_surface_passes
from .stages import Pass

BODY_FORCE = "body_force"      # the budget term of g

# the moving bodies' kinematic tables (lesph.motion.TABLES)
BODY_TABLES = "body_v body_a body_c body_w body_dw body_R"
WallStateIn = inputs("WallStateIn", f"kind N body u rho p V m g rho0 c0 {BODY_TABLES}",
                     __name__)
WallStateOut = outputs("WallStateOut", __name__, u=VECTOR, rho=SCALAR, p=SCALAR, V=SCALAR,
                       u_div=VECTOR)
WallStillIn = inputs("WallStillIn", "kind du dxdt", __name__, geometry=False)
WallStillOut = outputs("WallStillOut", __name__, du=VECTOR, dxdt=VECTOR)
FluidRatesIn = inputs("FluidRatesIn", f"x length per kind body m u acc drho pw g {BODY_TABLES}",
                      __name__, geometry=False)
FluidRatesTransportIn = inputs("FluidRatesTransportIn",
                               f"x length per kind body m u dxdt acc drho pw g {BODY_TABLES}",
                               __name__, geometry=False)
FluidRatesOut = outputs("FluidRatesOut", __name__, dxdt_f=VECTOR, acc_f=VECTOR, drho_f=SCALAR,
                        pw_f=POWER)
RATES = ("dxdt_f", "acc_f", "drho_f")


def rigid_ops(DIM, ROTATION):
    """Inline kinematics of a particle i of a moving body b from the tables of
    :mod:`lesph.motion` in the inputs P: ``velocity(i, b, P)`` = V + Omega x r and
    ``acceleration(i, b, P)`` = A + alpha x r + Omega x (Omega x r), r = x_i - c_b (minimum
    image), by :func:`rigid_body_velocity_i` and :func:`rigid_body_acceleration_i`; without
    ROTATION V and A (no body rotates: nothing else is computed).  Made afresh for each body
    (not cached): an inline function taking P is never shared by bodies whose P differ."""
    v = vector_ops(DIM)
    load = v.load
    if DIM == 2:
        @inline
        def rigid_u(V, Wr):
            return (rigid_body_velocity_i(V[0], Wr[0]), rigid_body_velocity_i(V[1], Wr[1]))

        @inline
        def rigid_a(A, ar, WWr):
            return (rigid_body_acceleration_i(A[0], ar[0], WWr[0]),
                    rigid_body_acceleration_i(A[1], ar[1], WWr[1]))
    else:
        @inline
        def rigid_u(V, Wr):
            return (rigid_body_velocity_i(V[0], Wr[0]), rigid_body_velocity_i(V[1], Wr[1]),
                    rigid_body_velocity_i(V[2], Wr[2]))

        @inline
        def rigid_a(A, ar, WWr):
            return (rigid_body_acceleration_i(A[0], ar[0], WWr[0]),
                    rigid_body_acceleration_i(A[1], ar[1], WWr[1]),
                    rigid_body_acceleration_i(A[2], ar[2], WWr[2]))

    @inline
    def arm(i, b, P):
        return v.disp(load(P.body_c, b), load(P.x, i), v.tup(P.length), v.tup(P.per))

    @inline
    def velocity(i, b, P):
        if not ROTATION:
            return load(P.body_v, b)
        return rigid_u(load(P.body_v, b), v.spin(P.body_w, b, arm(i, b, P)))

    @inline
    def acceleration(i, b, P):
        if not ROTATION:
            return load(P.body_a, b)
        r = arm(i, b, P)
        return rigid_a(load(P.body_a, b), v.spin(P.body_dw, b, r),
                       v.spin(P.body_w, b, v.spin(P.body_w, b, r)))

    return velocity, acceleration


@lru_cache(maxsize=None)
def wall_state_body(DIM, FREE_SLIP=False, MOTION=False, ROTATION=False):
    """The ``wall_state`` pass: on a wall particle w, the sums over fluid neighbours f of W_wf,
    p_f W_wf, rho_f (x_w - x_f) W_wf and u_f W_wf, closed by :func:`wall_pressure_i`,
    :func:`density_linear_i`, :func:`wall_noslip_velocity_i` and, for the continuity term,
    :func:`wall_divergence_velocity_i` with the wall particle's normal projector N
    (:mod:`lesph.geometry`): the components in N's range are the normal ones; fluid particles
    gather nothing and copy their u, rho, p, V (and u as u_div).  FREE_SLIP: the tangential
    components of u~ (outside N's range) are the fluid's mean, :func:`wall_free_slip_velocity_i`.
    MOTION: a wall particle of a moving body b (``body``) has the body's acceleration at its
    place as a_w in its pressure and its own velocity as its tangential one in the continuity
    term; ROTATION: some body rotates, and a particle's normal projector is R_b N R_b^T, turned
    with its body (:mod:`lesph.motion`)."""
    v = vector_ops(DIM)
    load, store, zero, axpy, dot = v.load, v.store, v.zero, v.axpy, v.dot
    _, rigid_acceleration = rigid_ops(DIM, ROTATION)

    @inline
    def active(i, P):
        return P.kind[i] == WALL

    @inline
    def projector_row(N, a):
        """1 if row a of the row-major projector N is e_a, 0 if it is zero, -1 otherwise."""
        unit, zero_row = True, True
        for b in range(DIM):
            e = 1.0 if b == a else 0.0
            unit = unit and N[a * DIM + b] == e
            zero_row = zero_row and N[a * DIM + b] == 0.0
        return 1 if unit else (0 if zero_row else -1)

    @inline
    def init(i, P):
        return 0, (0.0, 0.0, zero(), zero())

    @inline
    def pair(c, acc, j, x_ji, r2, r, F, P):
        sW, spW, srW, suW = acc
        if P.kind[j] == FLUID:
            w = wendland_c2_W(r, P.h, P.kernel_norm)
            # r_wf = x_w - x_f = -x_ji
            sW += w
            spW += P.p[j] * w
            srW = axpy(-P.rho[j] * w, x_ji, srW)
            suW = axpy(w, load(P.u, j), suW)
        return (sW, spW, srW, suW)

    @inline
    def finish(i, c, acc, P, O):
        if P.kind[i] == WALL:
            sW, spW, srW, suW = acc
            N = v.mload(P.N, i)
            if MOTION:
                b = P.body[i]
                g_rel = v.axpy(-1.0, rigid_acceleration(i, b, P), v.tup(P.g))
                moves = b > 0
                if ROTATION and moves:
                    R = v.mload(P.body_R, b)
                    N = v.mmul_t(v.mmul_t(R, N), R)      # R N R^T (N symmetric)
            else:
                g_rel = v.tup(P.g)
                moves = False
            p_w = wall_pressure_i(spW, dot(g_rel, srW), sW)
            rho_w = density_linear_i(p_w, P.rho0, P.c0)
            O.p[i] = p_w
            O.rho[i] = rho_w
            O.V[i] = particle_volume_i(P.m[i], rho_w)
            general = False
            # along a box's axes (N's rows e_a or 0) each component is split on its own: the
            # products N u below are then not needed
            for a in range(DIM):
                u_ns = wall_noslip_velocity_i(P.u[a, i], suW[a], sW)
                # the fluid's Shepard mean: a free-slip wall's tangential u~, and a sliding
                # wall's tangential velocity in the continuity term
                u_mean = wall_free_slip_velocity_i(suW[a], sW)
                row = projector_row(N, a)
                general = general or row == -1
                O.u[a, i] = wall_split_velocity_i(u_mean, u_ns, 0.0, 0.0, row) \
                    if FREE_SLIP else u_ns
                O.u_div[a, i] = wall_split_velocity_i(
                    wall_tangential_velocity_i(P.u[a, i], u_mean, moves), u_ns, 0.0, 0.0, row)
            if general:
                # a wall particle of a smooth surface (N = n n^T): the rows mix components;
                # O.u holds u~ = u_ns on the rows of -1 and O.u_div the tangential u_t
                for a in range(DIM):
                    O.u[a, i] = wall_noslip_velocity_i(P.u[a, i], suW[a], sW)
                    O.u_div[a, i] = wall_free_slip_velocity_i(suW[a], sW)
                u_ns, u_mean = load(O.u, i), load(O.u_div, i)
                for a in range(DIM):
                    O.u_div[a, i] = wall_tangential_velocity_i(P.u[a, i], u_mean[a], moves)
                u_t = load(O.u_div, i)
                N_ns, N_t, N_mean = v.matvec(N, u_ns), v.matvec(N, u_t), v.matvec(N, u_mean)
                for a in range(DIM):
                    row = projector_row(N, a)
                    if FREE_SLIP:
                        O.u[a, i] = wall_split_velocity_i(u_mean[a], u_ns[a], N_mean[a],
                                                          N_ns[a], row)
                    O.u_div[a, i] = wall_split_velocity_i(u_t[a], u_ns[a], N_t[a], N_ns[a],
                                                          row)
        else:
            O.p[i] = P.p[i]
            O.rho[i] = P.rho[i]
            O.V[i] = P.V[i]
            store(O.u, i, load(P.u, i))
            store(O.u_div, i, load(P.u, i))

    return pair_gather(v, init, pair, finish, "walls.wall_state",
                       f"DIM={DIM},free_slip={FREE_SLIP},motion={MOTION},rotation={ROTATION}",
                       active=active)


@lru_cache(maxsize=None)
def wall_still_body(DIM):
    """du and dx/dt zero on walls, copied on fluid particles."""

    @body(f"DIM={DIM}", stage="walls.wall_still")
    def still(i, P, O):
        fluid = P.kind[i] == FLUID
        for a in range(DIM):
            O.du[a, i] = P.du[a, i] if fluid else 0.0
            O.dxdt[a, i] = P.dxdt[a, i] if fluid else 0.0

    return still


@lru_cache(maxsize=None)
def fluid_rates_body(DIM, TRANSPORT, BUDGET, NB, MOTION=False, ROTATION=False):
    """dx/dt (u, or the scheme's dx/dt with TRANSPORT), du/dt + g and drho/dt on fluid particles,
    zero on walls; with BUDGET, the NB - 1 term powers on fluid particles and, in the last
    column, the power of the body force m_i u_i . g   [docs/physics.md §7, §11.2].  MOTION: a
    wall particle of a moving body b has dx/dt = u_w and du/dt = a_w, the rigid body's
    velocity and acceleration at its place and the stage time (:mod:`lesph.motion`; ROTATION:
    some body rotates; its u here is the wall state's no-slip mirror, not its own)."""
    v = vector_ops(DIM)
    load, store, dot, axpy = v.load, v.store, v.dot, v.axpy
    rigid_velocity, rigid_acceleration = rigid_ops(DIM, ROTATION)

    @body(f"DIM={DIM},transport={TRANSPORT},budget={BUDGET},nb={NB},motion={MOTION},"
          f"rotation={ROTATION}", stage="walls.fluid_rates")
    def fluid_rates(i, P, O):
        fluid = P.kind[i] == FLUID
        g = v.tup(P.g)
        if fluid:
            store(O.dxdt_f, i, load(P.dxdt, i) if TRANSPORT else load(P.u, i))
            store(O.acc_f, i, axpy(1.0, g, load(P.acc, i)))
            O.drho_f[i] = P.drho[i]
        elif MOTION:            # a constant: the branch is compiled out without moving bodies
            b = P.body[i]
            if b > 0:
                store(O.dxdt_f, i, rigid_velocity(i, b, P))
                store(O.acc_f, i, rigid_acceleration(i, b, P))
            else:
                store(O.dxdt_f, i, v.zero())
                store(O.acc_f, i, v.zero())
            O.drho_f[i] = 0.0
        else:
            store(O.dxdt_f, i, v.zero())
            store(O.acc_f, i, v.zero())
            O.drho_f[i] = 0.0
        if BUDGET:
            for q in range(NB - 1):
                O.pw_f[i, q] = P.pw[i, q] if fluid else 0.0
            O.pw_f[i, NB - 1] = term_power_i(P.m[i], dot(load(P.u, i), g), 0.0, 0.0) \
                if fluid else 0.0

    return fluid_rates


def _wall_state(scheme, terms):
    return wall_state_body(scheme.dim, scheme.setup.free_slip, scheme.motion, scheme.rotation)


def _wall_still(scheme, terms):
    return wall_still_body(scheme.dim)


def _fluid_rates(transport):
    def make(scheme, terms):
        return fluid_rates_body(scheme.dim, transport, scheme.budget, len(scheme.budget_terms),
                                scheme.motion, scheme.rotation)
    return make


WALL_STATE = Pass("wall_state", _wall_state, WallStateIn, WallStateOut,
                  reads=("x", "kind", "u", "rho", "p"), replaces=True,
                  source="Adami, Hu & Adams 2012, eqs. 22-23, 27; docs/physics.md §11.1")
WALL_STILL = Pass("wall_still", _wall_still, WallStillIn, WallStillOut, replaces=True,
                  source="docs/physics.md §11.1")


def complete(stages, rates, free_surface: bool = False
             ) -> tuple[tuple[Pass, ...], tuple[str, str, str]]:
    """The stage list of a scheme with walls, and the names of its three rates
    (dx/dt, du/dt, drho/dt).  ``stages`` must start with the EOS pass; ``rates`` are the
    scheme's RATES, whose last two are its ``acc`` and ``drho`` outputs.  ``free_surface``:
    the passes of :mod:`lesph.schemes.free_surface` follow the one that computes du."""
    if stages[0].name != "eos" or tuple(rates[1:]) != ("acc", "drho"):
        raise ValueError("walls need a stage list that starts with 'eos' and rates "
                         "(dx/dt, 'acc', 'drho')")
    transport = rates[0] != "u"
    out = [stages[0], WALL_STATE]
    for p in stages[1:]:
        # a gather that takes the kinds tells fluid from wall neighbours, and takes their
        # velocity u_div in the continuity term (the rates passes); kind is
        # static, so the halo has it without a refresh
        reads = p.reads + tuple(f for f in ("kind", "u_div")
                                if f in p.In._fields and f not in p.reads)
        out.append(replace(p, reads=reads,
                           reduce=tuple(r for r in p.reduce if r[0] != "power")))
        if "du" in p.Out._fields:
            if free_surface:
                out.extend(free_surface_passes.PASSES)
            out.append(WALL_STILL)
    out.append(Pass("fluid_rates", _fluid_rates(transport),
                    FluidRatesTransportIn if transport else FluidRatesIn, FluidRatesOut,
                    reduce=(("power", "sum", "pw_f"),),
                    source="docs/physics.md §7, §11.2"))
    return tuple(out), RATES
