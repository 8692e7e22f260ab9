"""lesph.results: a run directory read back -- the series as written, every snapshot in time
order, the last checkpoint in id order equal to the run's final state -- and one-line errors
for what a directory lacks."""

import numpy as np
import pytest

from lesph import io as lio
from lesph.app import start
from lesph.results import Results, ResultsError
from test_simulation import tg_params


def test_results_read_back_what_the_run_wrote(tmp_path):
    d = tmp_path / "r"
    sim = start(tg_params(time__max_steps=4, output__snapshot_every=0.004), d, progress=False)
    r = Results(d)
    assert r.case == "taylor_green" and r.case_params["L_dx"] == 24
    cols, rows = lio.read_csv(d / "timeseries.csv")
    assert list(r.series) == cols
    assert np.array_equal(r.series["E_K"], [row[cols.index("E_K")] for row in rows])
    assert r.series["dt_limit"].dtype.kind == "U"
    snaps = list(r.snapshots())
    assert [t for t, _, _ in snaps] == r.times and len(snaps) >= 3
    assert r.times == sorted(r.times) and r.times[-1] == pytest.approx(sim.t)
    t, pts, f = r.snapshot()
    assert t == r.times[-1] and np.array_equal(pts, snaps[-1][1])
    ck = r.checkpoint()
    o = np.argsort(sim.state.id)
    for k in ("x", "u", "rho", "id"):
        assert np.array_equal(ck[k], np.asarray(getattr(sim.state, k))[..., o]), k


def test_results_of_a_directory_without_a_run(tmp_path):
    with pytest.raises(ResultsError, match="no params.toml"):
        Results(tmp_path)
    (tmp_path / "params.toml").write_text('case = "taylor_green"\n')
    r = Results(tmp_path)
    with pytest.raises(ResultsError, match="timeseries.csv"):
        r.series
    with pytest.raises(ResultsError, match="no snapshots"):
        r.snapshot()
    with pytest.raises(ResultsError, match="no checkpoint"):
        r.checkpoint()
    assert r.times == []
