"""The Taylor-Green case: its starts, the check of its parameters and the verdict line."""

import numpy as np
import pytest

from lesph.cases import taylor_green as tg
from lesph.config import ConfigError
from lesph.runconfig import resolve
from lesph.simulation import Simulation


@pytest.mark.parametrize("start", ["packed", "lattice"])
def test_initial_state(start, tmp_path, monkeypatch):
    monkeypatch.setenv("LESPH_CACHE", str(tmp_path))
    p = resolve({"taylor_green": {"L_dx": 24, "start": start}})
    assert p["scheme"] == "ql_delta_les"          # the default scheme is the seed's
    sim = Simulation(p)
    sim.initialise()
    st = sim.state
    k = 2 * np.pi
    assert np.allclose(st.u[0], np.sin(k * st.x[0]) * np.cos(k * st.x[1]), atol=1e-14)
    assert np.allclose(st.m.sum() / st.rho.sum(), 1.0 / st.n, rtol=1e-12)   # V = L^2 / N
    distinct = np.unique(np.round(st.x[0], 12)).size
    assert (distinct > st.n // 2) == (start == "packed")


def test_packed_start_takes_no_perturbation():
    with pytest.raises(ConfigError, match="perturb applies to the lattice start only"):
        resolve({"taylor_green": {"perturb": 0.1}})
    resolve({"taylor_green": {"perturb": 0.1, "start": "lattice"}})


def test_verdict_is_the_max_u_error_against_the_exact_decay():
    p = resolve({"taylor_green": {"L_dx": 24, "start": "lattice"}})
    params, setup = p["taylor_green"], tg.setup(p["taylor_green"])
    t = np.linspace(0.0, 2.0, 21)
    exact = tg.exact_umax(params, setup, t)
    err = np.zeros_like(t)
    err[5], err[-1] = -0.046, -0.021
    line = tg.verdict(params, setup, {"t": t, "u_max": exact * (1 + err)})
    assert line.endswith("-2.10% at tU/L = 2; largest -4.60% at tU/L = 0.5"), line
    assert exact[0] == 1.0 and exact[-1] == pytest.approx(np.exp(-2 * 0.01 * (2 * np.pi) ** 2 * 2))


@pytest.mark.slow
def test_default_case_error_against_the_exact_decay(tmp_path):
    """The embedded default (packed start, ql_delta_les, L/dx = 100, to tU/L = 2): the max|u|
    error measured in validation/taylor_green/start.md is +0.05 % at tU/L = 2 and at most
    -0.28 % over the run (bounds 0.5 % and 1 %); the lattice start loses 4.6 %."""
    from lesph.app import start
    sim = start(resolve({}), tmp_path / "run", progress=False)
    cols = sim.series_columns()
    series = {c: np.array([r[cols.index(c)] for r in sim.series]) for c in ("t", "u_max")}
    p = sim.case_params
    err = tg.umax_errors(p, sim.setup, series["t"], series["u_max"])
    assert sim.t == 2.0 and abs(err[-1]) < 0.005 and np.abs(err).max() < 0.01, err
