"""Global diagnostics of a particle state: energies, momentum, health, enstrophy.

Per-particle contributions are written by bodies and summed by the backend in a fixed order,
so every figure is bitwise independent of the thread count.

    E_K = 1/2 sum_i m_i |u_i|^2,   E_C = sum_i m_i e(rho_i)            [docs/physics.md §7]
    P   = sum_i m_i u_i,  sum_i m_i |u_i|  (the scale for momentum errors),  max_i |u_i|
    Z   = 1/2 sum_i V_i |omega_i|^2,  omega from the renormalised velocity gradient  [§9.1]

and the probes a case may ask for [§11.6]: the pressure at a point, as the Shepard interpolation
of the fluid's pressure, the fluid's furthest extent along an axis (a surge front), and the
kinetic energy held by a set of Fourier modes of u (E_TG, [§9.4]).
"""

from __future__ import annotations

import math
from collections import namedtuple
from functools import lru_cache

import numpy as np

from .gather import body, inline, inputs
from .operators import geometry, gradient_pass, sph_operators
from .particles import FLUID
from .physics.energy import potential_energy_i
from .kernels import kernel_norm, wendland_c2_W
from .physics.eos import compressible_energy_i, particle_volume_i, pressure_linear_i
from .vec import vector_ops

SumsIn = namedtuple("SumsIn", "u rho m kind rho0 c0", module=__name__)
SumsOut = namedtuple("SumsOut", "ek ec mom mu_abs u_norm")
PotentialIn = namedtuple("PotentialIn", "x m kind g", module=__name__)
PotentialOut = namedtuple("PotentialOut", "ep")
HealthIn = namedtuple("HealthIn", "x u rho rho0 band lo length per", module=__name__)
HealthOut = namedtuple("HealthOut", "flag dev")
ProbeIn = namedtuple("ProbeIn", "x u rho m kind point axis rho0 c0 h norm", module=__name__)
ProbeOut = namedtuple("ProbeOut", "num den")
ExtentIn = namedtuple("ExtentIn", "x kind axis", module=__name__)
ExtentOut = namedtuple("ExtentOut", "s")
ModesIn = namedtuple("ModesIn", "x u rho m kind K", module=__name__)
ModesOut = namedtuple("ModesOut", "s m_fluid")
VolumeIn = namedtuple("VolumeIn", "m rho", module=__name__)
VolumeOut = namedtuple("VolumeOut", "V")
VorticityIn = inputs("VorticityIn", "u V kind", __name__)
VorticityOut = namedtuple("VorticityOut", "omega z")

# a probe point is wet where the Shepard sum of the fluid's kernel weights reaches this: a
# quarter of a full support, half of what a point on a flat wall face under water has
WET_SHEPARD = 0.25

# health flags of a particle, in the order they are reported
OK, NON_FINITE, OUT_OF_BAND, LOST = 0, 1, 2, 3


@lru_cache(maxsize=None)
def sums_body(DIM):
    """Per-particle terms of the global sums: 1/2 m|u|^2, m e(rho), m u, m|u|, |u| of fluid
    particles (wall particles count as zero: the sums are the fluid's)."""

    @body(f"DIM={DIM}", stage="diagnostics.sums")
    def sums(i, P, O):
        m_i = P.m[i] if P.kind[i] == FLUID else 0.0
        u2 = 0.0
        for a in range(DIM):
            u_a = P.u[a, i] if P.kind[i] == FLUID else 0.0
            u2 += u_a * u_a
            O.mom[a, i] = m_i * u_a
        O.ek[i] = 0.5 * m_i * u2
        O.ec[i] = m_i * compressible_energy_i(P.rho[i], P.rho0, P.c0)
        u_norm = math.sqrt(u2)
        O.u_norm[i] = u_norm
        O.mu_abs[i] = m_i * u_norm

    return sums


@lru_cache(maxsize=None)
def potential_body(DIM):
    """Per-particle E_P of the fluid particles (:func:`potential_energy_i`; 0 on walls)."""

    @body(f"DIM={DIM}", stage="diagnostics.potential")
    def potential(i, P, O):
        g_x = 0.0
        for a in range(DIM):
            g_x += P.g[a] * P.x[a, i]
        O.ep[i] = potential_energy_i(P.m[i], g_x) if P.kind[i] == FLUID else 0.0

    return potential


@lru_cache(maxsize=None)
def probe_body(DIM, VELOCITY=False):
    """Per-particle terms of the Shepard interpolation of the pressure at a point g:
    num_i = p_i W(|g - x_i|) V_i and den_i = W(|g - x_i|) V_i of fluid particles, 0 on walls
    (p_i of the EOS, :func:`pressure_linear_i`; V_i = m_i / rho_i); VELOCITY: of the velocity
    component u_i[axis] instead of p_i."""

    @body(f"DIM={DIM},velocity={VELOCITY}", stage="diagnostics.probe")
    def probe(i, P, O):
        r2 = 0.0
        for a in range(DIM):
            d = P.point[a] - P.x[a, i]
            r2 += d * d
        w = 0.0
        if P.kind[i] == FLUID:
            w = wendland_c2_W(math.sqrt(r2), P.h, P.norm) * particle_volume_i(P.m[i], P.rho[i])
        O.den[i] = w
        if VELOCITY:
            O.num[i] = w * P.u[P.axis, i]
        else:
            O.num[i] = w * pressure_linear_i(P.rho[i], P.rho0, P.c0)

    return probe


@lru_cache(maxsize=None)
def extent_body(DIM):
    """s_i = x_i[axis] of fluid particles, -inf on walls (the fluid's extent is max_i s_i)."""

    @body(f"DIM={DIM}", stage="diagnostics.extent")
    def extent(i, P, O):
        O.s[i] = P.x[P.axis, i] if P.kind[i] == FLUID else -math.inf

    return extent


@lru_cache(maxsize=None)
def modes_body(DIM):
    """Per-particle terms of the Fourier sums S_k = sum_f V_f u_f exp(-i k . x_f) of the fluid
    at the wave vectors K[q] (q = 0 .. nk-1): s[(2q) DIM + a] = V u_a cos(k . x) and
    s[(2q + 1) DIM + a] = -V u_a sin(k . x) (the real and imaginary parts of component a), and
    m_fluid = m of fluid particles (0 on walls); V_f = m_f / rho_f."""

    @body(f"DIM={DIM}", stage="diagnostics.modes")
    def modes(i, P, O):
        fluid = P.kind[i] == FLUID
        V = particle_volume_i(P.m[i], P.rho[i]) if fluid else 0.0
        O.m_fluid[i] = P.m[i] if fluid else 0.0
        for q in range(P.K.shape[0]):
            phase = 0.0
            for a in range(DIM):
                phase += P.K[q, a] * P.x[a, i]
            c = V * math.cos(phase)
            sn = -V * math.sin(phase)
            for a in range(DIM):
                O.s[2 * q * DIM + a, i] = c * P.u[a, i]
                O.s[(2 * q + 1) * DIM + a, i] = sn * P.u[a, i]

    return modes


def mode_energy_from_sums(S, M: float, volume: float) -> float:
    """E_modes = (M / A) sum_{k in K} |S_k|^2 (J; J/m in 2D)   [docs/physics.md §9.4].

    S: the sums S_k (real and imaginary parts of every component, as :func:`modes_body` lays
    them out), one k of each pair +-k (u is real: S_-k = conj S_k, hence no factor 1/2); M the
    fluid's mass, A the box volume.  By Parseval, 1/2 rho_bar A sum over +-K of |u_hat_k|^2 with
    u_hat_k = S_k / A and the mean density rho_bar = M / A: for a field made of these modes
    alone it equals E_K (1/2 sum m |u|^2) to the quadrature's error."""
    S = np.asarray(S, dtype=float)
    return float(M / volume * np.dot(S, S))


@lru_cache(maxsize=None)
def health_body(DIM):
    """flag[i]: NON_FINITE (position, velocity or density not finite), OUT_OF_BAND
    (|rho/rho0 - 1| > band), LOST (outside the box on a non-periodic axis) or OK;
    dev[i] = |rho_i/rho0 - 1|."""

    @body(f"DIM={DIM}", stage="diagnostics.health")
    def health(i, P, O):
        finite = math.isfinite(P.rho[i])
        lost = False
        for a in range(DIM):
            finite = finite and math.isfinite(P.x[a, i]) and math.isfinite(P.u[a, i])
            if P.per[a] == 0:
                s = P.x[a, i] - P.lo[a]
                lost = lost or s < 0.0 or s >= P.length[a]
        dev = abs(P.rho[i] / P.rho0 - 1.0)
        O.dev[i] = dev
        if not finite:
            O.flag[i] = NON_FINITE
        elif dev > P.band:
            O.flag[i] = OUT_OF_BAND
        elif lost:
            O.flag[i] = LOST
        else:
            O.flag[i] = OK

    return health


@lru_cache(maxsize=None)
def volume_body():
    @body(stage="diagnostics.volume")
    def volume(i, P, O):
        O.V[i] = particle_volume_i(P.m[i], P.rho[i])

    return volume


@lru_cache(maxsize=None)
def vorticity_body(DIM):
    """omega_i = curl of the renormalised velocity gradient G^L_i (scalar in 2D, vector in 3D),
    z_i = 1/2 V_i |omega_i|^2 (0 on wall particles)."""
    v = vector_ops(DIM)
    op = sph_operators(DIM)

    if DIM == 2:
        @inline
        def finish(i, c, acc, P, O):
            B, G, grho, S = acc
            w = v.curl(op.renormalised_vector(G, op.correction_inverse(B)))
            O.omega[i] = w
            O.z[i] = 0.5 * P.V[i] * w * w if P.kind[i] == FLUID else 0.0
    else:
        @inline
        def finish(i, c, acc, P, O):
            B, G, grho, S = acc
            w = v.curl(op.renormalised_vector(G, op.correction_inverse(B)))
            v.store(O.omega, i, w)
            O.z[i] = 0.5 * P.V[i] * v.dot(w, w) if P.kind[i] == FLUID else 0.0

    return gradient_pass(DIM, finish, "diagnostics.vorticity", "omega", CORRECTED=True,
                         VELOCITY=True)


class Diagnostics:
    """The global diagnostics of one run, on its backend (work arrays kept between calls)."""

    def __init__(self, backend, dim: int, halo=None):
        from .halo import Halo
        self.backend = backend
        self.dim = dim
        # the owned particles, and the sums over every process's
        self.halo = halo or Halo(backend)
        self._arrays: dict = {}
        self._fluid = None
        self._nk = 0            # wave vectors the "modes" work array is sized for

    def _work(self, kind: str, n: int):
        """The work arrays of one diagnostic for n particles (made on first use: a run that
        only checks its health carries no others)."""
        a = self._arrays.get(kind)
        if a is None or a[-1].shape[0] != n:       # the last field is (n,)
            be, d = self.backend, self.dim
            vec = (d, n)
            a = {"sums": lambda: SumsOut(be.empty(n), be.empty(n), be.empty(vec), be.empty(n),
                                         be.empty(n)),
                 "health": lambda: HealthOut(be.empty(n, dtype=np.int8), be.empty(n)),
                 "vorticity": lambda: VorticityOut(be.empty(n) if d == 2 else be.empty(vec),
                                                   be.empty(n)),
                 "volume": lambda: VolumeOut(be.empty(n)),
                 "potential": lambda: PotentialOut(be.empty(n)),
                 "probe": lambda: ProbeOut(be.empty(n), be.empty(n)),
                 "extent": lambda: ExtentOut(be.empty(n)),
                 "modes": lambda: ModesOut(be.empty((2 * d * self._nk, n)), be.empty(n))}[kind]()
            self._arrays[kind] = a
        return a

    def summary(self, u, rho, m, rho0, c0, kind=None) -> dict:
        """E_K, E_C, momentum P_x.., sum m|u|, max|u| of the fluid (``kind``: the particle
        kinds, None for all fluid); rho_min, rho_max of all particles."""
        be, halo = self.backend, self.halo
        n = u.shape[1]
        k = halo.owned(n)
        o = self._work("sums", n)
        be.launch(sums_body(self.dim), k, SumsIn(u, rho, m, self._kinds(kind, n), rho0, c0), o)
        out = {"E_K": float(halo.sum(o.ek)), "E_C": float(halo.sum(o.ec))}
        mom = be.to_host(halo.sum(o.mom, axis=1))
        for a, c in enumerate("xyz"[: self.dim]):
            out[f"P_{c}"] = float(mom[a])
        out.update({"sum_m_abs_u": float(halo.sum(o.mu_abs)), "u_max": halo.max(o.u_norm),
                    "rho_min": halo.min(rho), "rho_max": halo.max(rho)})
        return out

    def potential_energy(self, x, m, g, kind=None) -> float:
        """E_P = -sum_f m_f g . x_f of the fluid particles in the body force g (a tuple per unit
        mass; J, J/m per unit depth in 2D)   [docs/physics.md §11.2]."""
        be, halo = self.backend, self.halo
        n = x.shape[1]
        o = self._work("potential", n)
        be.launch(potential_body(self.dim), halo.owned(n),
                  PotentialIn(x, m, self._kinds(kind, n),
                              be.constant(np.array(g, dtype=np.float64))), o)
        return float(halo.sum(o.ep))

    def point_value(self, x, rho, m, kind, point, rho0, c0, h, wet=WET_SHEPARD, u=None,
                       axis=None) -> float:
        """The pressure at ``point`` (a tuple of DIM coordinates, Pa) as the Shepard interpolation
        of the fluid particles' pressure  [docs/physics.md §11.6]::

            p(g) = sum_f p_f W(|g - x_f|) V_f / sum_f W(|g - x_f|) V_f,

        0 where the point is dry: where sum_f W V_f < ``wet`` (a full support of fluid sums to 1,
        half a support, a point on a flat wall face, to about 1/2).  With ``u`` and ``axis``: the
        velocity component u[axis] likewise (m/s)."""
        be, halo = self.backend, self.halo
        n = x.shape[1]
        o = self._work("probe", n)
        velocity = axis is not None
        be.launch(probe_body(self.dim, velocity), halo.owned(n),
                  ProbeIn(x, u if velocity else x, rho, m, kind,
                          be.constant(np.array(point, dtype=np.float64)),
                          int(axis) if velocity else 0, rho0, c0, h,
                          kernel_norm(self.dim, h)), o)
        den = float(halo.sum(o.den))
        return float(halo.sum(o.num)) / den if den >= wet else 0.0

    def extent(self, x, kind, axis: int) -> float:
        """max_f x_f[axis] over the fluid particles (m): a surge front's position."""
        be, halo = self.backend, self.halo
        n = x.shape[1]
        o = self._work("extent", n)
        be.launch(extent_body(self.dim), halo.owned(n), ExtentIn(x, kind, axis), o)
        return float(halo.max(o.s))

    def mode_energy(self, x, u, rho, m, kind, K, volume: float) -> float:
        """The kinetic energy the fluid holds in the Fourier modes +-k, k in K (a sequence of
        wave vectors, one of each +- pair, rad/m), by direct quadrature over the particles
        with their volumes V = m / rho; ``volume``: the box's (m^3; m^2 in 2D)
        [docs/physics.md §9.4]."""
        be, halo = self.backend, self.halo
        n = x.shape[1]
        K = np.asarray(K, dtype=np.float64).reshape(-1, self.dim)
        if self._nk != K.shape[0]:
            self._nk = K.shape[0]
            self._arrays.pop("modes", None)
        o = self._work("modes", n)
        be.launch(modes_body(self.dim), halo.owned(n),
                  ModesIn(x, u, rho, m, self._kinds(kind, n), be.constant(K)), o)
        S = be.to_host(halo.sum(o.s, axis=1))
        return mode_energy_from_sums(S, float(halo.sum(o.m_fluid)), volume)

    def first_bad_particle(self, x, u, rho, pid, rho0, band, box):
        """The worst unhealthy particle, of every process's, as (id, position, reason): the
        non-finite one of smallest id, else the one with the largest density deviation beyond
        the band, else the one of smallest id outside the box on a non-periodic axis; None
        when all are healthy."""
        be, halo = self.backend, self.halo
        n = x.shape[1]
        k = halo.owned(n)
        o = self._work("health", n)
        lo, length, per = (be.constant(a) for a in box.arrays())
        be.launch(health_body(self.dim), k, HealthIn(x, u, rho, rho0, band, lo, length, per), o)
        if halo.max(o.flag[:k]) <= OK:
            return None
        flag, ids = be.to_host(o.flag)[:k], be.to_host(pid)[:k]
        mine = None
        # candidates sort by (kind, key, id): lower first
        for kind in (NON_FINITE, OUT_OF_BAND, LOST):
            bad = np.flatnonzero(flag == kind)
            if bad.size:
                if kind == OUT_OF_BAND:
                    dev = be.to_host(o.dev)[bad]
                    i = int(bad[np.lexsort((ids[bad], -dev))[0]])
                    key = -float(dev.max())
                else:
                    i = int(bad[np.argmin(ids[bad])])
                    key = 0.0
                r = float(be.to_host(rho)[i])
                why = ("non-finite position, velocity or density" if kind == NON_FINITE else
                       f"density rho = {r:.6g} outside rho0 (1 +- {band:g})" if
                       kind == OUT_OF_BAND else "left the domain")
                mine = (kind, key, int(ids[i]), tuple(float(v) for v in be.to_host(x)[:, i]),
                        why)
                break
        best = halo.pick(mine)
        return best[2], np.array(best[3]), best[4]

    def vorticity(self, x, u, V, nlist, h, kind=None):
        """omega from the renormalised velocity gradient [docs/physics.md §9.1]: (n,) in 2D, (3, n)
        in 3D; units 1/s.  Also fills the enstrophy density of :meth:`enstrophy`."""
        n = x.shape[1]
        o = self._work("vorticity", n)
        self.halo.refresh(("x", "u", "V"), {"x": x, "u": u, "V": V})
        self.backend.launch(vorticity_body(self.dim), self.halo.owned(n),
                            VorticityIn(*geometry(x, nlist, h), u, V, self._kinds(kind, n)), o)
        return o.omega

    def _kinds(self, kind, n):
        if kind is None:
            if self._fluid is None or self._fluid.shape[0] != n:
                self._fluid = self.backend.zeros(n, dtype=np.int64)
            return self._fluid
        return kind

    def volumes(self, m, rho):
        """V_i = m_i / rho_i (a work array, overwritten by the next call)."""
        n = m.shape[0]
        o = self._work("volume", n)
        self.backend.launch(volume_body(), self.halo.owned(n), VolumeIn(m, rho), o)
        return o.V

    def enstrophy(self, x, u, rho, m, nlist, h, kind=None) -> float:
        """Enstrophy Z = 1/2 sum_f V_f |omega_f|^2 over fluid particles (m^2/s^2 per unit depth
        in 2D); the standard definition, not given in the seed.  Near a wall omega sees the
        walls' state velocity (their prescribed u)."""
        self.vorticity(x, u, self.volumes(m, rho), nlist, h, kind)
        return float(self.halo.sum(self._arrays["vorticity"].z))
