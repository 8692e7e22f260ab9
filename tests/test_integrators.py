import numpy as np

from lesph.integrators import RK4
from lesph.schemes.base import Rates


def oscillator_error(dt, T=2.0):
    """x'' = -x via (x, u) with an extra decaying 'density' rho' = -rho; exact solution known."""
    x = np.array([[1.0]])
    u = np.array([[0.0]])
    rho = np.array([1.0])
    rhs = lambda x, u, r, s: Rates(u.copy(), -x.copy(), -r.copy())
    rk = RK4()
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
    RK4().step(x, u, rho, 0.1, rhs, lambda y: None, first_rates=k1)
    assert calls == [0, 1, 2, 3]
    assert np.array_equal(x, x0) and np.array_equal(u, u0)


def test_tableau_using_older_stages_is_refused():
    import pytest
    from lesph.integrators import RungeKutta
    class Heun3(RungeKutta):              # only the previous stage's rates: accepted
        A = ((), (1.0 / 3.0,), (0.0, 2.0 / 3.0))
        b = (0.25, 0.0, 0.75)
    assert Heun3().stages == 3
    with pytest.raises(TypeError, match="previous stage"):
        class Bad(RungeKutta):            # noqa: F841  (stage 2 uses k_0)
            A = ((), (0.5,), (0.25, 0.25))
            b = (0.2, 0.3, 0.5)
