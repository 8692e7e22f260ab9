"""Prescribed motion of wall bodies   [docs/physics.md §11.8].

A case names its moving wall bodies by number (``Particles.body`` = 1, 2, ...; 0 for walls that
do not move) and gives each a :class:`Motion`, a rigid motion: a translation X(t) and a rotation
by the angle theta(t) about a pivot that moves with the body,

    c(t) = c_0 + X(t) - X(t_0),      R(t) = rotation by theta(t) - theta(t_0),

where t_0 is the time at which the case's particles show the body (0, or the source run's time
of a run started with ``--init-from``) and c_0 the pivot's position then.  A wall particle of
the body at x, r = x - c(t), has the rigid body's velocity and acceleration

    u_w = V + Omega x r,      a_w = A + alpha x r + Omega x (Omega x r)

(V = dX/dt, A = dV/dt, Omega = dtheta/dt along the rotation axis, alpha = dOmega/dt; in 2D the
axis is z and Omega x r = Omega (-r_y, r_x)); the integrator's rates of its particles are
dx_w/dt = u_w and du_w/dt = a_w, so that the particles follow the body to the time
integration's order; the wall pass sees a_w in Adami's wall pressure (g - a_w), the particle's
own motion as its tangential velocity in the continuity term, and its normal projector turned
with the body, N(t) = R(t) N(t_0) R(t)^T (the ``N`` field keeps N(t_0)).  Every right-hand side
is evaluated at its stage time t + c_s dt.

The kinematics of all bodies at a stage time are small tables (columns by body number, column 0
at rest) that the backends receive as constants: one evaluation of the case's Python functions
per stage, nothing per particle.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from .config import ConfigError

# the kinematic tables the wall passes read, by constant name: (rows in 2D, rows in 3D)
TABLES = {"body_v": (2, 3), "body_a": (2, 3), "body_c": (2, 3), "body_w": (1, 3),
          "body_dw": (1, 3), "body_R": (4, 9)}


class Motion:
    """The rigid motion of a wall body.

    Translation: ``displacement(t) -> DIM numbers`` (m), or only ``velocity(t)`` (m/s) for a body
    that does not rotate; ``acceleration(t)`` (m/s^2).  Rotation: ``angle(t) -> number`` (rad,
    counter-clockwise about z in 2D, right-handed about the unit ``axis`` in 3D) about the pivot
    ``centre`` (DIM numbers, m: where it is at the time the case's particles show the body; it
    moves with the displacement); ``angular_velocity(t)`` (rad/s), ``angular_acceleration(t)``
    (rad/s^2).  A derivative not given is a central difference of the function it derives from,
    with step ``step`` s (times max(1, |t|)), and a second derivative of displacement or angle
    with step 100 ``step``: give the derivatives where they are known.
    """

    def __init__(self, velocity: Callable | None = None, acceleration: Callable | None = None,
                 *, displacement: Callable | None = None, angle: Callable | None = None,
                 angular_velocity: Callable | None = None,
                 angular_acceleration: Callable | None = None,
                 centre=None, axis=None, step: float = 1e-6):
        functions = {"velocity": velocity, "acceleration": acceleration,
                     "displacement": displacement, "angle": angle,
                     "angular_velocity": angular_velocity,
                     "angular_acceleration": angular_acceleration}
        for name, f in functions.items():
            if f is not None and not callable(f):
                raise ConfigError(f"Motion: {name} must be a function of t, got {f!r}")
        if all(f is None for f in functions.values()):
            raise ConfigError("Motion: give a velocity or displacement, an angle, or both")
        rotates = angle is not None or angular_velocity is not None
        if (angular_velocity is not None or angular_acceleration is not None) and angle is None:
            raise ConfigError("Motion: a rotation needs its angle(t) (the normals turn with it)")
        if acceleration is not None and velocity is None and displacement is None:
            raise ConfigError("Motion: an acceleration needs its velocity or displacement")
        if rotates and displacement is None and velocity is not None:
            raise ConfigError("Motion: a rotating body that also translates needs its "
                              "displacement(t) (its pivot moves with it)")
        if rotates and centre is None:
            raise ConfigError("Motion: a rotation needs its centre (the pivot)")
        if not rotates and (centre is not None or axis is not None):
            raise ConfigError("Motion: centre and axis belong to a rotation (give its angle)")
        self.functions = functions
        self.rotates = rotates
        self.centre = None if centre is None else _numbers("centre", centre)
        self.axis = None
        if axis is not None:
            a = _numbers("axis", axis)
            if a.shape != (3,) or not np.linalg.norm(a) > 0:
                raise ConfigError(f"Motion: axis must be 3 numbers, not all zero, got "
                                  f"{tuple(a)}")
            self.axis = a / np.linalg.norm(a)
        self.step = float(step)

    # ----------------------------------------------------------------- evaluation
    def _value(self, name, t, n):
        return _vector(name, self.functions[name], t, n)

    def _derivative(self, name, t, n, order):
        """d^order/dt^order of function ``name`` at t by central differences."""
        if order == 1:
            h = self.step * max(1.0, abs(t))
            return (self._value(name, t + h, n) - self._value(name, t - h, n)) / (2 * h)
        h = 100.0 * self.step * max(1.0, abs(t))
        return (self._value(name, t + h, n) - 2.0 * self._value(name, t, n)
                + self._value(name, t - h, n)) / (h * h)

    def _rate(self, t, n, names):
        """(value, first derivative, second derivative) of the chain ``names`` = (position,
        velocity, acceleration) function names, each given or differentiated; zeros where the
        chain is empty."""
        pos, vel, acc = (self.functions[k] for k in names)
        if pos is None and vel is None:
            z = np.zeros(n)
            return z, z, z
        X = self._value(names[0], t, n) if pos is not None else None
        V = self._value(names[1], t, n) if vel is not None else \
            self._derivative(names[0], t, n, 1)
        if acc is not None:
            A = self._value(names[2], t, n)
        elif vel is not None:
            A = self._derivative(names[1], t, n, 1)
        else:
            A = self._derivative(names[0], t, n, 2)
        return X, V, A

    def at(self, t: float, dim: int) -> tuple[np.ndarray, np.ndarray]:
        """(V(t), A(t)), the translation's velocity and acceleration, as float64 arrays of DIM
        numbers; a non-finite or misshapen value is a :class:`ConfigError`."""
        _, V, A = self._rate(t, dim, ("displacement", "velocity", "acceleration"))
        return V, A

    def kinematics(self, t: float, t0: float, dim: int) -> dict[str, np.ndarray]:
        """The body's columns of the tables :data:`TABLES` at time t (particles shown at t0):
        V, A, the pivot c, Omega and alpha (1 number in 2D, the axial vector in 3D) and the
        row-major rotation R from t0 to t."""
        if self.rotates and dim == 3 and self.axis is None:
            raise ConfigError("Motion: a rotation in 3D needs its axis")
        if self.rotates and dim == 2 and self.axis is not None:
            raise ConfigError("Motion: a 2D rotation is about z; give no axis")
        if self.centre is not None and self.centre.shape != (dim,):
            raise ConfigError(f"Motion: centre has {self.centre.size} numbers for a {dim}D case")
        X, V, A = self._rate(t, dim, ("displacement", "velocity", "acceleration"))
        nw = TABLES["body_w"][dim - 2]
        out = {"body_v": V, "body_a": A, "body_c": np.zeros(dim), "body_w": np.zeros(nw),
               "body_dw": np.zeros(nw), "body_R": np.eye(dim).reshape(-1)}
        if self.rotates:
            th, W, dW = self._rate(t, 1, ("angle", "angular_velocity", "angular_acceleration"))
            th0 = self._value("angle", t0, 1)
            c = self.centre.copy()
            if self.functions["displacement"] is not None:
                c += X - self._value("displacement", t0, dim)
            axis = np.array([1.0]) if dim == 2 else self.axis
            out.update(body_c=c, body_w=W[0] * axis, body_dw=dW[0] * axis,
                       body_R=rotation(float(th[0] - th0[0]), dim, self.axis).reshape(-1))
        return out


def rotation(angle: float, dim: int, axis=None) -> np.ndarray:
    """The rotation matrix by ``angle`` (rad): counter-clockwise in 2D, right-handed about the
    unit ``axis`` in 3D (Rodrigues: R = I + sin(a) K + (1 - cos(a)) K^2, K = [axis]_x)."""
    c, s = math.cos(angle), math.sin(angle)
    if dim == 2:
        return np.array([[c, -s], [s, c]])
    k = np.asarray(axis, dtype=np.float64)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def _numbers(what: str, v) -> np.ndarray:
    try:
        a = np.asarray(v, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"Motion: {what} is not numbers: {e}") from None
    if not np.isfinite(a).all():
        raise ConfigError(f"Motion: {what} is not finite: {tuple(a)}")
    return a


def _vector(what: str, f: Callable, t: float, dim: int) -> np.ndarray:
    try:
        v = f(t)
    except Exception as e:                  # the case's own function: one line, not a traceback
        raise ConfigError(f"Motion: {what}({t:g}) raised {type(e).__name__}: {e}") from None
    try:
        v = np.asarray(v, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as e:
        raise ConfigError(f"Motion: {what}({t:g}) is not {dim} numbers: {e}") from None
    if v.shape != (dim,):
        raise ConfigError(f"Motion: {what}({t:g}) gave {v.size} numbers, expected {dim}")
    if not np.isfinite(v).all():
        raise ConfigError(f"Motion: {what}({t:g}) is not finite: {tuple(v)}")
    return v


def check(motions: dict, dim: int) -> dict:
    """The case's motions checked: body numbers >= 1, each a :class:`Motion` whose functions
    give finite numbers of the right count at t = 0."""
    if not isinstance(motions, dict):
        raise ConfigError(f"motion() must return a dict of body number -> Motion, got "
                          f"{type(motions).__name__}")
    for b, m in motions.items():
        if not isinstance(b, (int, np.integer)) or b < 1:
            raise ConfigError(f"motion(): body numbers are 1, 2, ... (0 does not move), got {b!r}")
        if not isinstance(m, Motion):
            raise ConfigError(f"motion(): body {b} must have a Motion, got {m!r}")
        try:
            m.kinematics(0.0, 0.0, dim)
        except ConfigError as e:
            raise ConfigError(f"motion(): body {b}: {e}") from None
    return dict(motions)


def rotates(motions: dict) -> bool:
    """Whether any of the bodies rotates (the wall passes then compile the rotation terms)."""
    return any(m.rotates for m in motions.values())


def table(motions: dict, t: float, t0: float, dim: int, nbody: int) -> dict[str, np.ndarray]:
    """The kinematic tables :data:`TABLES` of bodies 0 .. nbody at time t (particles shown at
    t0), each (rows, nbody + 1), column b of body b; bodies without a motion (0 among them) at
    rest (R = I)."""
    out = {k: np.zeros((rows[dim - 2], nbody + 1)) for k, rows in TABLES.items()}
    out["body_R"][:] = np.eye(dim).reshape(-1, 1)
    for b, m in motions.items():
        if b <= nbody:
            for k, col in m.kinematics(t, t0, dim).items():
                out[k][:, b] = col
    return out


def rigid_velocity(tables: dict, x: np.ndarray, body: np.ndarray) -> np.ndarray:
    """u_w = V + Omega x (x - c) of particles at x (DIM, n) of bodies ``body`` (host arrays;
    the velocity a moving body's particles start with)."""
    from .physics.walls import rigid_body_velocity_i
    dim = x.shape[0]
    r = x - tables["body_c"][:, body]
    W = tables["body_w"][:, body]
    Wr = np.stack([-W[0] * r[1], W[0] * r[0]]) if dim == 2 else np.cross(W.T, r.T).T
    return np.stack([rigid_body_velocity_i(tables["body_v"][a, body], Wr[a])
                     for a in range(dim)])


def stage_time(t: float, dt: float, c: float) -> float:
    """t + c dt (exactly t at c = 0 and t + dt at c = 1)."""
    return t + c * dt
