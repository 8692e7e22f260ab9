"""Run directories: restart bitwise, restart with new schedules or a new skin, refusals."""

import numpy as np
import pytest

from lesph.app import restart, start
from test_simulation import state_of, tg_params


@pytest.mark.parametrize("skin", [1.0, 0.0])
def test_restart_bitwise(tmp_path, skin):
    # skin 1.0 dx rebuilds every few steps, so step n is not a build step and the restarted
    # run must restore the neighbour table from the checkpointed build positions
    n = 13
    one = start(tg_params(time__max_steps=2 * n, numerics__neighbour_skin=skin),
                tmp_path / "one", progress=False)
    half = tmp_path / "half"
    start(tg_params(time__max_steps=n, numerics__neighbour_skin=skin), half, progress=False)
    two = restart(half, {"time.max_steps": 2 * n}, progress=False)
    assert one.step_count == two.step_count == 2 * n
    assert one.t == two.t
    a, b = state_of(one), state_of(two)
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    # the restarted run continued the time series instead of starting a new one
    assert [r[1] for r in two.series] == list(range(0, 2 * n + 1))
    # and the energy budget (checkpointed work integrals) continued bitwise too
    assert np.array_equal(one.work, two.work)
    cols = one.series_columns()
    for c in ("Q_nu", "Q_p", "E_residual"):
        k = cols.index(c)
        assert one.series[-1][k] == two.series[-1][k], c


def test_restart_may_change_the_skin(tmp_path):
    """The skin decides which pairs beyond R are listed, not the pairs used: a restart with
    another skin continues the same solution (to round-off: the cell grid, hence the particle
    and neighbour order, differs)."""
    n = 13
    one = start(tg_params(time__max_steps=2 * n, numerics__neighbour_skin=1.0),
                tmp_path / "one", progress=False)
    half = tmp_path / "half"
    start(tg_params(time__max_steps=n, numerics__neighbour_skin=1.0), half, progress=False)
    two = restart(half, {"time.max_steps": 2 * n, "numerics.neighbour_skin": 0.25},
                  progress=False)
    assert two.nlist.skin == 0.25 * two.setup.dx and two.step_count == 2 * n
    a, b = state_of(one), state_of(two)
    for k in a:
        assert np.abs(a[k] - b[k]).max() <= 1e-12 * np.abs(a[k]).max(), k


def test_restart_schedule_follows_new_intervals(tmp_path):
    from lesph.config import ConfigError
    d = tmp_path / "r"
    start(tg_params(time__max_steps=3, output__snapshot_every=0.0), d, progress=False)
    # from "first and last only" to every 0.01: the schedule is derived from t, not stored
    sim = restart(d, {"time.t_end": 0.05, "time.max_steps": 0, "output.snapshot_every": 0.01},
                  progress=False)
    t_restart = sim.series[3][0]
    times = [t for t, _ in sim.out.pvd.entries]
    assert t_restart > 0.02            # the first run ended (last snapshot) after t = 0.02
    assert [round(t, 12) for t in times if t > t_restart] == [0.03, 0.04, 0.05]
    # and back to 0: must terminate with a last snapshot only
    sim = restart(d, {"time.t_end": 0.07, "output.snapshot_every": 0.0}, progress=False)
    assert sim.t == 0.07 and sim.out.pvd.entries[-1][0] == 0.07
    with pytest.raises(ConfigError, match="time.t_end = 0.001 is not after"):
        restart(d, {"time.t_end": 0.001}, progress=False)


def test_restart_refuses_hand_edited_physics(tmp_path):
    from lesph.rundir import RunDirError
    d = tmp_path / "r"
    start(tg_params(time__max_steps=2), d, progress=False)
    text = (d / "params.toml").read_text().replace("Re = 100.0", "Re = 5.0")
    (d / "params.toml").write_text(text)
    with pytest.raises(RunDirError, match="taylor_green.Re in params.toml differs"):
        restart(d, {"time.max_steps": 4}, progress=False)


def test_restart_of_a_checkpoint_older_than_a_parameter(tmp_path):
    """A checkpoint written before a parameter existed (its params lack the key) restarts when
    the key is at its default, the former behaviour, and is refused when it is not."""
    from lesph import io
    from lesph.rundir import RunDirError
    d = tmp_path / "r"
    start(tg_params(scheme="ql_delta_les", time__max_steps=2), d, progress=False)
    ck = sorted((d / "checkpoints").glob("ckpt_*.h5"))[-1]
    arrays, attrs = io.read_checkpoint(ck)
    assert attrs["params"]["ql_delta_les"].pop("shift_scale") == 1.0
    io.write_checkpoint(ck, arrays, attrs)
    text = (d / "params.toml").read_text()
    (d / "params.toml").write_text(text.replace("shift_scale = 1.0", "shift_scale = 0.5"))
    with pytest.raises(RunDirError, match="ql_delta_les.shift_scale in params.toml differs"):
        restart(d, {"time.max_steps": 3}, progress=False)
    (d / "params.toml").write_text(text)
    assert restart(d, {"time.max_steps": 3}, progress=False).step_count == 3


def test_time_series_types_survive_restart(tmp_path):
    d = tmp_path / "r"
    start(tg_params(time__max_steps=2), d, progress=False)
    before = (d / "timeseries.csv").read_text()
    restart(d, {"time.max_steps": 2}, progress=False)      # nothing to do: same file
    assert (d / "timeseries.csv").read_text() == before


@pytest.mark.parametrize("chosen, expect", [
    ("velocity", ["id", "kind", "velocity"]),
    ("p, delta_u", ["delta_u", "id", "kind", "p"]),
])
def test_snapshot_fields_are_the_chosen_ones_and_priced_as_written(tmp_path, chosen, expect):
    """output.snapshot_fields: every snapshot has the chosen fields with id and kind, the
    same values as in a run that writes all of them, and lesph's disk estimate (the pricing
    layout) within 0.5 % of the file (float32)."""
    from lesph import io
    from lesph.io.vtk import vtp_size
    from lesph.pricing import snapshot_layout
    from lesph.simulation import Simulation
    over = {"time__max_steps": 2, "output__snapshot_precision": "float32",
            "delta_sph__shifting": True}
    runs = {}
    for name, fields in (("some", chosen), ("all", "all")):
        start(tg_params(**over, output__snapshot_fields=fields), tmp_path / name,
              progress=False)
        snaps = sorted((tmp_path / name / "particles").glob("*.vtp"))
        runs[name] = [io.read_vtp(f) for f in snaps]
    for (pts, d), (pts_all, d_all) in zip(runs["some"], runs["all"]):
        assert sorted(d) == expect
        assert np.array_equal(pts, pts_all)
        for k in expect:
            assert np.array_equal(d[k], d_all[k]), k
    sim = Simulation(tg_params(**over, output__snapshot_fields=chosen))
    sim.initialise()
    size = vtp_size(sim.state.n, snapshot_layout(sim), 2, "float32")
    last = sorted((tmp_path / "some" / "particles").glob("*.vtp"))[-1]
    assert abs(last.stat().st_size / size - 1) < 5e-3
