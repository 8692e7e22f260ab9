"""lesph study / lesph report on a tiny decaying-turbulence matrix (one short run)."""

import shutil

import pytest

from lesph import report
from lesph.cli import main
from lesph.study import StudyError, points, study

T_END = 0.05
ARGS = dict(L_dx=[32], Re=[1e4], t_end=T_END, threads=1, times=(T_END,), pressure_times=[T_END])


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    msgs = []
    rc = study("headway-fig3", out=out, log=msgs.append, **ARGS)
    assert rc == 0, msgs
    return out, msgs


def test_study_runs_and_reports(done):
    out, msgs = done
    d = out / "runs" / "ql_delta_les_Re1e+04_Ldx32_seed1"
    assert (d / "params.toml").exists() and (d / "checkpoints").is_dir()
    assert any("ran in" in m for m in msgs)
    md = (out / "summary_headway-fig3.md").read_text()
    assert "| ql_delta_les | 1e+04 | 32 |" in md
    assert (out / "budget_headway-fig3.png").stat().st_size > 0
    run = report.load_run(d)
    q = run.series
    assert abs(q["t"][-1] - T_END) < 1e-12
    # the full scheme's budget closes far below the dissipated energy (must-show: < 1 %)
    dissipated = q["Q_nu"][-1] + q["Q_T"][-1] + q["Q_delta"][-1]
    assert dissipated > 0 and abs(q["E_residual"][-1]) < 1e-3 * dissipated


def test_study_reuses_finished_runs(done):
    out, _ = done
    msgs = []
    assert study("headway-fig3", out=out, log=msgs.append, **ARGS) == 0
    assert any("reused" in m for m in msgs) and not any("ran in" in m for m in msgs)


def test_study_refuses_a_run_dir_with_other_physics(done, tmp_path):
    out, _ = done
    src = out / "runs" / "ql_delta_les_Re1e+04_Ldx32_seed1"
    dst = tmp_path / "runs" / src.name
    shutil.copytree(src, dst)
    toml = (dst / "params.toml").read_text().replace("C_S = 0.12", "C_S = 0.2")
    (dst / "params.toml").write_text(toml)
    with pytest.raises(StudyError, match="ql_delta_les.C_S"):
        study("headway-fig3", out=tmp_path, log=lambda m: None, **ARGS)


def test_points_and_presets():
    pts = points("headway-fig1", [300, 150], seeds=[1, 2])
    assert len(pts) == 3 * 2 * 2 and pts[0].L_dx == 150
    assert {p.Re for p in pts} == {1e4}
    assert points("headway-fig3", [150], [1])[1].name == "ql_delta_les_Re1e+06_Ldx150_seed1"
    with pytest.raises(StudyError, match="unknown preset"):
        points("fig5", [150], [1])
    with pytest.raises(StudyError, match="--L-dx"):
        points("headway-fig1", [], [1])


def test_report_cli(done, tmp_path, capsys):
    out, _ = done
    d = str(out / "runs" / "ql_delta_les_Re1e+04_Ldx32_seed1")
    # two pressure times (the start and the end): a figure and a table row each
    rc = main(["report", d, "--out", str(tmp_path), "--times", str(T_END),
               "--pressure-time", "0", str(T_END)])
    assert rc == 0
    md = (tmp_path / "summary.md").read_text()
    for section in ("## Energy spectra", "## Heat budget", "## Pressure", "## Energy and"):
        assert section in md
    for t in (0, T_END):
        assert (tmp_path / f"pressure_t{t:g}_Ldx32.png").exists()
        assert f"| ql_delta_les | 1e+04 | 32 | {t:g} | " in md.split("## Pressure")[1]
    assert main(["report", d, "--out", str(tmp_path), "--figures", "spectra,movie"]) == 2
    assert "unknown figure" in capsys.readouterr().err
    assert main(["report", str(tmp_path), "--out", str(tmp_path)]) == 2
    assert "no params.toml" in capsys.readouterr().err


def test_study_cli_errors(capsys, tmp_path):
    assert main(["study", "nope", "--out", str(tmp_path)]) == 2
    assert "unknown preset" in capsys.readouterr().err
    assert main(["study", "headway-fig1", "--jobs", "0", "--out", str(tmp_path)]) == 2


def test_study_reuses_a_run_made_before_a_parameter_existed(done, tmp_path):
    """A finished run whose params.toml predates a parameter (the key absent; the default keeps
    the former behaviour) is reused, not refused."""
    out, _ = done
    src = out / "runs" / "ql_delta_les_Re1e+04_Ldx32_seed1"
    dst = tmp_path / "runs" / src.name
    shutil.copytree(src, dst)
    toml = (dst / "params.toml").read_text()
    assert "shift_scale = 1.0\n" in toml
    (dst / "params.toml").write_text(toml.replace("shift_scale = 1.0\n", ""))
    msgs = []
    assert study("headway-fig3", out=tmp_path, log=msgs.append, **ARGS) == 0
    assert any("reused" in m for m in msgs) and not any("ran in" in m for m in msgs)


def test_report_of_a_short_run_defaults_to_its_own_snapshots(done, tmp_path, capsys):
    """A run that ends before the seed's times: the report's default times are its own
    snapshot times (so tables are not empty), a requested time it lacks is named in one line,
    and nothing of matplotlib's reaches the terminal."""
    out, _ = done
    d = out / "runs" / "ql_delta_les_Re1e+04_Ldx32_seed1"
    run = report.load_run(d)
    assert report.choose_times([run]) == ([T_END], [T_END])
    assert main(["report", str(d), "--out", str(tmp_path / "a")]) == 0
    err = capsys.readouterr().err
    assert "no snapshot" not in err and "warning" not in err.lower()
    md = (tmp_path / "a" / "summary.md").read_text()
    # the spectra and pressure tables have a row at the run's last snapshot
    assert md.count(f"| ql_delta_les | 1e+04 | 32 | {T_END:g} |") == 3
    assert (tmp_path / "a" / f"pressure_t{T_END:g}_Ldx32.png").exists()
    assert main(["report", str(d), "--out", str(tmp_path / "b"), "--times", "1", "2",
                 "--pressure-time", str(T_END)]) == 0
    lines = [ln for ln in capsys.readouterr().err.splitlines() if "no snapshot" in ln]
    assert len(lines) == 1 and d.name in lines[0] and "t = 1, 2 " in lines[0]


def test_vary_names_the_runs_off_the_defaults_and_refuses_bad_keys():
    pts = points("headway-fig3", [150], [1], Re=[1e4],
                 vary=["ql_delta_les.sgs_model=smagorinsky,wale",
                       "ql_delta_les.eddy_operator=monaghan_gingold,morris"])
    assert [p.name for p in pts] == [
        "ql_delta_les_Re1e+04_Ldx150_seed1",
        "ql_delta_les+eddy_operator-morris_Re1e+04_Ldx150_seed1",
        "ql_delta_les+sgs_model-wale_Re1e+04_Ldx150_seed1",
        "ql_delta_les+sgs_model-wale+eddy_operator-morris_Re1e+04_Ldx150_seed1"]
    assert pts[3].raw(5.0, 1)["ql_delta_les"] == {"sgs_model": "wale", "eddy_operator": "morris"}
    # a scheme the study does not run, a key it lacks, a value its key refuses
    for bad, match in (("sps.C_s=0.1", "not a scheme of this study"),
                       ("ql_delta_les.nope=1", "has no key 'nope'"),
                       ("ql_delta_les.sgs_model=dynamic", "sgs_model"),
                       ("ql_delta_les.C_S", "expected")):
        with pytest.raises(StudyError, match=match):
            points("headway-fig3", [150], [1], vary=[bad])


def test_a_varied_study_reuses_the_default_run_and_labels_the_variant(done, capsys):
    """--vary over sgs_model: the smagorinsky point is the study's existing run (reused), the
    wale point runs, and the report names it by its key (tables and figure labels)."""
    out, _ = done
    msgs = []
    assert study("headway-fig3", out=out, log=msgs.append,
                 vary=["ql_delta_les.sgs_model=smagorinsky,wale"], **ARGS) == 0
    assert sum("reused" in m and "ql_delta_les_Re1e+04_Ldx32_seed1" in m for m in msgs) == 1
    assert any("ql_delta_les+sgs_model-wale_Re1e+04_Ldx32_seed1: ran" in m for m in msgs)
    md = (out / "summary_headway-fig3.md").read_text()
    assert "| ql_delta_les (sgs_model=wale) | 1e+04 | 32 |" in md
    assert "QL-δ-LES-SPH (sgs_model=wale), Re 1e+04, L/Δx 32" in md
    assert "| ql_delta_les | 1e+04 | 32 |" in md
