"""lesph.motion: a body's velocity and acceleration at a time, its table, the checks of a
case's motions, and a moving wall in a run: its velocity and position follow the prescribed
motion to the time integration's order."""

import math

import numpy as np
import pytest

from lesph.config import ConfigError
from lesph.motion import Motion, check, rigid_velocity, rotation, stage_time, table


def test_acceleration_by_differences_equals_the_derivative():
    m = Motion(lambda t: (math.sin(3 * t), t * t))
    V, A = m.at(0.7, 2)
    np.testing.assert_allclose(V, [math.sin(2.1), 0.49])
    np.testing.assert_allclose(A, [3 * math.cos(2.1), 1.4], rtol=1e-8)
    T = table({2: m, 1: Motion(lambda t: (1.0, 0.0), lambda t: (0.0, 0.0))}, 0.7, 0.0, 2, 2)
    V, A = T["body_v"], T["body_a"]
    assert V.shape == (2, 3) and (V[:, 0] == 0).all() and (V[:, 1] == (1.0, 0.0)).all()
    np.testing.assert_allclose(A[:, 2], [3 * math.cos(2.1), 1.4], rtol=1e-8)
    assert (T["body_R"] == np.eye(2).reshape(-1, 1)).all() and (T["body_w"] == 0).all()
    assert stage_time(1.0, 0.1, 0.0) == 1.0 and stage_time(1.0, 0.1, 1.0) == 1.0 + 0.1


def test_rigid_kinematics_from_displacement_and_angle():
    """A body given by its displacement X(t) and angle theta(t) about a pivot: V, A, Omega and
    alpha by differences equal the derivatives (second differences to 1e-6), the pivot moves
    with X from where it was at t0, R turns by theta(t) - theta(t0); in 3D about the unit
    axis (R orthogonal, R axis = axis); the rigid velocity V + Omega x r at points."""
    X = lambda t: (math.sin(3 * t), t * t)                                  # noqa: E731
    th = lambda t: 0.3 * math.sin(2 * t)                                    # noqa: E731
    m = Motion(displacement=X, angle=th, centre=(1.0, 2.0))
    t, t0 = 0.7, 0.2
    k = m.kinematics(t, t0, 2)
    np.testing.assert_allclose(k["body_v"], [3 * math.cos(2.1), 1.4], rtol=1e-8)
    np.testing.assert_allclose(k["body_a"], [-9 * math.sin(2.1), 2.0], rtol=1e-6)
    np.testing.assert_allclose(k["body_c"], np.add((1.0, 2.0), np.subtract(X(t), X(t0))),
                               rtol=1e-15)
    np.testing.assert_allclose(k["body_w"], [0.6 * math.cos(1.4)], rtol=1e-8)
    np.testing.assert_allclose(k["body_dw"], [-1.2 * math.sin(1.4)], rtol=1e-6)
    np.testing.assert_allclose(k["body_R"], rotation(th(t) - th(t0), 2).reshape(-1), rtol=1e-15)
    a = th(t) - th(t0)
    assert np.allclose(k["body_R"], [math.cos(a), -math.sin(a), math.sin(a), math.cos(a)])
    x = np.array([[2.0, 0.0], [2.0, 1.0]])               # two points, (DIM, n)
    T = table({1: m}, t, t0, 2, 1)
    u = rigid_velocity(T, x, np.array([1, 1]))
    r = x - k["body_c"][:, None]
    np.testing.assert_allclose(u, k["body_v"][:, None] + k["body_w"][0] * np.stack([-r[1], r[0]]),
                               rtol=1e-14)
    m3 = Motion(angle=lambda t: 2.0 * t, centre=(0.0, 0.0, 0.0), axis=(1.0, 2.0, 2.0))
    k3 = m3.kinematics(0.4, 0.0, 3)
    R = k3["body_R"].reshape(3, 3)
    ax = np.array([1.0, 2.0, 2.0]) / 3.0
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(R @ ax, ax, atol=1e-15)
    np.testing.assert_allclose(np.trace(R), 1 + 2 * math.cos(0.8), rtol=1e-15)
    np.testing.assert_allclose(k3["body_w"], 2.0 * ax, rtol=1e-8)
    z = Motion(angle=lambda t: 2.0 * t, centre=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 5.0))
    np.testing.assert_allclose(z.kinematics(0.4, 0.0, 3)["body_R"].reshape(3, 3)[:2, :2],
                               rotation(0.8, 2), atol=1e-16)


@pytest.mark.parametrize("motions, msg", [
    ({0: Motion(lambda t: (0.0, 0.0))}, "body numbers are 1, 2"),
    ({1: (0.0, 0.0)}, "body 1 must have a Motion"),
    ({1: Motion(lambda t: (math.nan, 0.0))}, r"velocity\(0\) is not finite"),
    ({1: Motion(lambda t: (1.0, 0.0, 0.0))}, "gave 3 numbers, expected 2"),
    ({1: Motion(angle=lambda t: (t, t), centre=(0, 0))}, r"angle\(0\) gave 2 numbers"),
    ({1: Motion(angle=lambda t: t, centre=(0, 0), axis=(0, 0, 1))}, "2D rotation is about z"),
    ({1: Motion(angle=lambda t: t, centre=(0, 0, 0))}, "centre has 3 numbers for a 2D case"),
    ({1: Motion(lambda t: 1 / 0)}, r"velocity\(0\) raised ZeroDivisionError"),
    ({1: Motion(lambda t: (0.0, 0.0), lambda t: "x")}, "acceleration"),
])
def test_bad_motions_are_one_line(motions, msg):
    with pytest.raises(ConfigError, match=msg) as e:
        check(motions, 2)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("make, msg", [
    (lambda: Motion(), "give a velocity or displacement"),
    (lambda: Motion(angle=lambda t: t), "a rotation needs its centre"),
    (lambda: Motion(angular_velocity=lambda t: 1.0, centre=(0, 0)), "needs its angle"),
    (lambda: Motion(velocity=(1.0, 0.0)), "velocity must be a function"),
    (lambda: Motion(velocity=lambda t: (1, 0), angle=lambda t: t, centre=(0, 0)),
     "needs its displacement"),
    (lambda: Motion(acceleration=lambda t: (0, 0)), "acceleration needs its velocity"),
    (lambda: Motion(velocity=lambda t: (1, 0), centre=(0, 0)), "centre and axis belong"),
    (lambda: Motion(angle=lambda t: t, centre=(0, 0, 0), axis=(0, 0, 0)), "not all zero"),
])
def test_bad_motion_definitions_are_one_line(make, msg):
    with pytest.raises(ConfigError, match=msg) as e:
        make()
    assert "\n" not in str(e.value)


def test_a_rotating_body_turns_its_normals_and_has_rigid_rates():
    """examples/taylor_couette.py (gap/dx = 8, the inner cylinder turning at Omega) after 4
    steps: the wall pass with the body's rotation R applied to the stored normals equals the
    wall pass of the same state whose normals were turned beforehand (R = I), field by field to
    1e-13 (only the rounding of R N R^T differs); the rotating body's particles get
    dx/dt = Omega x r and du/dt = -Omega^2 r exactly as the host computes them; the resting
    outer wall gets zero rates."""
    from pathlib import Path

    from lesph import motion
    from lesph.cases import load_file
    from lesph.particles import WALL
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation

    load_file(Path(__file__).resolve().parents[1] / "examples" / "taylor_couette.py")
    sim = Simulation(resolve({"case": "taylor_couette", "taylor_couette": {"gap_dx": 8},
                              "numerics": {"threads": 1}}))
    sim.initialise()
    for _ in range(4):
        sim.step()
    sim.valid_table()
    st, sc = sim.state, sim.scheme
    T = motion.table(sim.motions, sim.t, sim.motion_t0, 2, sim.nbody)
    assert abs(T["body_R"][1, 1] + np.sin(sim.t)) < 1e-15        # R turned by Omega t, Omega 1

    def rhs(N, tables):
        sc.set_body_motion(tables)
        r = sc.rhs(st.x, st.u, st.rho, st.m, sim.nlist, kind=st.kind, N=N, body=st.body)
        return {k: np.array(v) for k, v in sc.last.items() if isinstance(v, np.ndarray)} | {
            "dxdt": np.array(r.dxdt), "dudt": np.array(r.dudt)}

    a = rhs(st.N, T)
    inner = st.body == 1
    R = T["body_R"][:, 1].reshape(2, 2)
    N = st.N.copy()
    Ni = N[:, inner].T.reshape(-1, 2, 2)
    N[:, inner] = (R @ Ni @ R.T).reshape(-1, 4).T
    assert np.abs(N - st.N).max() > 0.1                          # the normals have turned
    b = rhs(N, T | {"body_R": np.eye(2).reshape(-1, 1).repeat(2, axis=1)})
    for k in ("u", "u_div", "p", "rho", "acc", "drho", "dxdt", "dudt"):
        scale = np.abs(a[k]).max()
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=1e-13 * scale, err_msg=k)
    x = st.x[:, inner]
    np.testing.assert_array_equal(a["dxdt"][:, inner], np.stack([-x[1], x[0]]))
    np.testing.assert_allclose(a["dudt"][:, inner], -x, rtol=1e-15)
    outer = (st.kind == WALL) & ~inner
    assert (a["dxdt"][:, outer] == 0).all() and (a["dudt"][:, outer] == 0).all()
