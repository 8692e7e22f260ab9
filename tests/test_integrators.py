import numpy as np

from lesph.integrators import RK4
from lesph.schemes.base import Rates
from helpers import BE


def oscillator_error(dt, T=2.0):
    """x'' = -x via (x, u) with an extra decaying 'density' rho' = -rho; exact solution known."""
    x = np.array([[1.0]])
    u = np.array([[0.0]])
    rho = np.array([1.0])
    rhs = lambda x, u, r, s: Rates(u.copy(), -x.copy(), -r.copy())
    rk = RK4(BE)
    for _ in range(int(round(T / dt))):
        x, u, rho = rk.step(x, u, rho, dt, rhs, lambda y: None)
    return max(abs(x[0, 0] - np.cos(T)), abs(u[0, 0] + np.sin(T)), abs(rho[0] - np.exp(-T)))


def test_rk4_fourth_order():
    e1 = oscillator_error(0.1)
    e2 = oscillator_error(0.05)
    order = np.log2(e1 / e2)
    assert 3.8 < order < 4.2


def test_inputs_not_modified_and_first_rates_reused():
    x = np.array([[1.0, 2.0]])
    u = np.array([[0.5, -0.5]])
    rho = np.array([1.0, 1.0])
    calls = []

    def rhs(x, u, r, s):
        calls.append(s)
        return Rates(u.copy(), -x.copy(), np.zeros_like(r))

    k1 = rhs(x, u, rho, 0)
    x0, u0 = x.copy(), u.copy()
    RK4(BE).step(x, u, rho, 0.1, rhs, lambda y: None, first_rates=k1)
    assert calls == [0, 1, 2, 3]
    assert np.array_equal(x, x0) and np.array_equal(u, u0)


def test_stage_updates_round_as_written():
    """The state updates are compiled without fast-math: y + a k rounds exactly as NumPy
    (no fused multiply-add), so the integrated state does not depend on the compiler."""
    rng = np.random.default_rng(0)
    x = rng.normal(size=(2, 1000))
    k = rng.normal(size=(2, 1000))
    rk = RK4(BE)
    y = np.empty_like(x)
    rk._update(y, x, 0.1234567, k)
    assert np.array_equal(y, x + 0.1234567 * k)
