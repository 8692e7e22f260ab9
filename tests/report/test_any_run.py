"""lesph report of a run of a case other than decaying_turbulence: the energies, the probes
(grouped by name, their last values in the table equal to the series') and the last
snapshot's fields; mixed with decaying-turbulence runs it is refused in one line."""

import numpy as np

from lesph import io as lio
from lesph.cli import main
from lesph.report.any_run import probe_columns, probe_groups
from lesph.runconfig import resolve
from lesph.app import start


def test_report_of_a_dam_break_run(tmp_path, capsys):
    run = tmp_path / "dam"
    start(resolve({"case": "dam_break", "scheme": "delta_sph", "dam_break": {"H_dx": 10},
                   "numerics": {"threads": 1}, "time": {"max_steps": 6},
                   "output": {"snapshot_every": 0.0}}), run, progress=False)
    cols, rows = lio.read_csv(run / "timeseries.csv")
    series = {c: np.array([r[k] for r in rows]) for k, c in enumerate(cols)}
    probes = probe_columns(series)
    assert probes == ["front", "p_gauge1", "p_gauge2", "p_gauge3", "p_gauge4"]
    assert probe_groups(probes) == {"front": ["front"], "p": probes[1:]}
    assert main(["report", str(run), "--out", str(tmp_path / "rep")]) == 0
    md = (tmp_path / "rep" / "summary.md").read_text()
    assert "## `dam`: dam_break with delta_sph" in md
    for c in probes:
        assert f"| {c} | {series[c][-1]:.6g} |" in md
    for fig in ("energies", "probes", "fields"):
        assert (tmp_path / "rep" / f"dam_{fig}.png").stat().st_size > 10_000, fig
    # with a decaying-turbulence run: refused
    dt = tmp_path / "dt"
    dt.mkdir()
    (dt / "params.toml").write_text('case = "decaying_turbulence"\n')
    capsys.readouterr()
    assert main(["report", str(run), str(dt), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "reported together" in err[0]
