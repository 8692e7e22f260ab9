"""A run's initial state from another run's checkpoint (lesph run --init-from): the fluid's u
and rho are the source's interpolated onto the new lattice, the walls and masses the case's,
the clock the source's; such a run restarts bitwise; mismatched sources are refused before
anything is written."""

import tomllib

import numpy as np
import pytest

from lesph.config import ConfigError
from lesph.init_from import RECORD, read_source
from lesph.io import read_checkpoint
from lesph.kernels import kernel_norm, smoothing_length, wendland_c2_W
from lesph.particles import FLUID, WALL
from lesph.app import restart, start
from lesph.rundir import RunDir
from lesph.runconfig import resolve
from lesph.simulation import Simulation


def cavity(L_dx, **over):
    raw = {"case": "lid_driven_cavity", "scheme": "ql_delta_les",
           "lid_driven_cavity": {"L_dx": L_dx}, "numerics": {"threads": 1},
           "output": {"snapshot_every": 0.0}, "time": {"t_end": 0.2}}
    for k, v in over.items():
        sec, key = k.split("__")
        raw.setdefault(sec, {})[key] = v
    return resolve(raw)


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    """A cavity run at L/dx = 12, 40 steps from rest (the lid's layer has formed)."""
    d = tmp_path_factory.mktemp("src") / "run"
    start(cavity(12, time__max_steps=40), d, progress=False)
    return d


def test_the_fluid_starts_with_the_source_interpolated_and_the_walls_as_the_case_has_them(
        source):
    """Every fluid particle of the L/dx = 20 lattice has u and rho equal (to round-off) to a
    brute-force Shepard sum over the source checkpoint's fluid particles with the source's
    kernel; the wall particles, the masses and the positions are those of a run started from
    rest; the clock is the checkpoint's."""
    params = cavity(20, time__t_end=1.0)
    sim = Simulation(params)
    sim.source = read_source(source, params)
    sim.initialise()
    rest = Simulation(params)
    rest.initialise()
    arrays, attrs = read_checkpoint(RunDir(source).checkpoint_paths()[-1])
    assert sim.t == attrs["t"] > 0 and sim.step_count == 0
    a, b = sim.state, rest.state
    ia, ib = np.argsort(a.id), np.argsort(b.id)
    for f in ("x", "m", "kind"):
        assert np.array_equal(getattr(a, f)[..., ia], getattr(b, f)[..., ib]), f
    wall = a.kind[ia] == WALL
    assert np.array_equal(a.u[:, ia][:, wall], b.u[:, ib][:, wall])
    assert np.array_equal(a.rho[ia][wall], b.rho[ib][wall])
    fl = arrays["kind"] == FLUID
    xs, us, rs = arrays["x"][:, fl], arrays["u"][:, fl], arrays["rho"][fl]
    Vs = arrays["m"][fl] / rs
    h = smoothing_length(1.0 / 12)
    norm = kernel_norm(2, h)
    mine = np.flatnonzero(a.kind == FLUID)
    for k in mine[:: max(1, len(mine) // 60)]:
        r = np.linalg.norm(xs - a.x[:, [k]], axis=0)
        w = np.array([wendland_c2_W(ri, h, norm) for ri in r]) * Vs
        np.testing.assert_allclose(a.u[:, k], (us * w).sum(axis=1) / w.sum(), rtol=1e-12,
                                   atol=1e-15)
        assert abs(a.rho[k] - (rs * w).sum() / w.sum()) < 1e-13
    # the source's lid layer came along: the fluid under the lid moves with it
    top = (a.kind == FLUID) & (a.x[1] > 1 - 2.0 / 20)
    assert a.u[0, top].mean() > 0.1 and np.all(b.u[:, b.kind == FLUID] == 0.0)


def test_a_run_initialised_from_another_restarts_bitwise(source, tmp_path):
    """12 steps straight, and 6 then 6 after a restart, from the same source: the same
    state; the series starts at the source's time and the record names the source."""
    n = 6
    p1 = cavity(20, time__max_steps=2 * n, time__t_end=1.0)
    p2 = cavity(20, time__max_steps=n, time__t_end=1.0)
    one = start(p1, tmp_path / "one", progress=False, source=read_source(source, p1))
    start(p2, tmp_path / "half", progress=False, source=read_source(source, p2))
    two = restart(tmp_path / "half", {"time.max_steps": 2 * n}, progress=False)
    assert one.step_count == two.step_count == 2 * n and one.t == two.t
    for f in ("x", "u", "rho", "id"):
        assert np.array_equal(getattr(one.state, f), getattr(two.state, f)), f
    rec = tomllib.loads((tmp_path / "one" / RECORD).read_text())
    _, attrs = read_checkpoint(RunDir(source).checkpoint_paths()[-1])
    assert rec["source"]["t"] == attrs["t"] == one.series[0][0]
    assert rec["source"]["step"] == 40 and rec["source_case"]["L_dx"] == 12


@pytest.mark.parametrize("over, match", [
    ({"time__t_end": 0.001}, "is not after the source's t"),
    ({"lid_driven_cavity__L": 2.0}, "not the same geometry"),
])
def test_a_source_that_does_not_fit_is_refused_and_nothing_is_written(source, tmp_path, over,
                                                                     match):
    params = cavity(20, **over)
    with pytest.raises(ConfigError, match=match):
        start(params, tmp_path / "out", progress=False, source=read_source(source, params))
    assert not (tmp_path / "out").exists()


def test_sources_that_are_not_runs_of_the_case_are_refused(source, tmp_path):
    tg = resolve({"case": "taylor_green", "taylor_green": {"L_dx": 16}})
    with pytest.raises(ConfigError, match="is a lid_driven_cavity run, not taylor_green"):
        read_source(source, tg)
    with pytest.raises(ConfigError, match="not a lesph run directory"):
        read_source(tmp_path, cavity(20))
    (tmp_path / "params.toml").write_text((source / "params.toml").read_text())
    with pytest.raises(ConfigError, match="has no checkpoint"):
        read_source(tmp_path, cavity(20))


def test_a_periodic_source_is_interpolated_across_its_faces(tmp_path):
    """Taylor-Green from a lattice run at L/dx = 32 (2 steps) onto one at 40: every fluid
    particle, those within a kernel radius of a periodic face too, gets the exact field to the
    smoothing error of the source's kernel (a particle that missed the images across a face
    would lose up to half its weights, and its value would be off by a sizeable part of U).
    A source periodic over another length (a channel at another H/dx, the same length_dx) is
    refused."""
    from lesph.cases import taylor_green as tg
    src = tmp_path / "tg32"
    base = {"case": "taylor_green", "scheme": "delta_sph", "numerics": {"threads": 1},
            "output": {"snapshot_every": 0.0}}
    start(resolve(base | {"taylor_green": {"L_dx": 32, "start": "lattice"},
                          "time": {"max_steps": 2}}), src, progress=False)
    params = resolve(base | {"taylor_green": {"L_dx": 40, "start": "lattice"}})
    sim = Simulation(params)
    sim.source = read_source(src, params)
    sim.initialise()
    st, cp = sim.state, params["taylor_green"]
    ue, _ = tg.exact(cp, sim.setup, st.x, sim.t)
    err = np.linalg.norm(st.u - ue, axis=0) / float(tg.exact_umax(cp, sim.setup, sim.t))
    L, R = cp["L"], 4.0 * cp["L"] / 32
    edge = np.any((st.x < R) | (st.x > L - R), axis=0)
    assert edge.sum() > 0.3 * st.n
    assert err[edge].max() < 1.05 * err[~edge].max()
    assert err.max() < 0.05
    ch = {"case": "poiseuille", "scheme": "delta_sph", "numerics": {"threads": 1},
          "output": {"snapshot_every": 0.0}, "time": {"max_steps": 1}}
    start(resolve(ch | {"poiseuille": {"H_dx": 8}}), tmp_path / "ch8", progress=False)
    with pytest.raises(ConfigError, match="periodic over .* in x, this run periodic over .*: not the same geometry"):
        read_source(tmp_path / "ch8", resolve(ch | {"poiseuille": {"H_dx": 10}}))
