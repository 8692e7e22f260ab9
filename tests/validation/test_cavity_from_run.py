"""validation/lid_driven_cavity/run.py --from-run, the path of the cavity runs too long for one
sitting: a `lesph run lid_driven_cavity` stopped at tU/L = 1 and continued by `lesph run
--restart` to tU/L = 2 on another thread count gives, read from its snapshots, the history the
script's own in-process run gives (L/dx = 8), and records the thread count beside it."""

import math
import subprocess
import sys

import numpy as np


def lesph(*args, cwd):
    r = subprocess.run([sys.executable, "-m", "lesph", *args], cwd=cwd, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]


def test_history_from_a_restarted_run_equals_the_scripts_own_run(tmp_path, cavity_script):
    lesph("run", "lid_driven_cavity", "--set", "scheme=ql_delta_les", "--set",
          "lid_driven_cavity.L_dx=8", "--set", "time.t_end=1", "--set", "numerics.threads=1",
          "--out", "RUN", "--quiet", cwd=tmp_path)
    lesph("run", "--restart", "RUN", "--set", "time.t_end=2", "--set", "numerics.threads=2",
          "--quiet", cwd=tmp_path)
    cavity_script.from_run(tmp_path / "RUN", tmp_path / "from_run")
    assert cavity_script.run("ql_delta_les", 100.0, 8, 2.0, "cpu", math.inf,
                             tmp_path / "direct") == "done"
    tag = "ql_delta_les_Re100_8"
    a, b = (np.loadtxt(tmp_path / d / f"{tag}.csv", delimiter=",", skiprows=1, ndmin=2)
            for d in ("from_run", "direct"))
    assert a[:, 0].tolist() == b[:, 0].tolist() == [1.0, 2.0]
    assert a[:, 1].tolist() == b[:, 1].tolist()                     # the steps
    # the deviations from Ghia and the depth outside: bitwise runs, float64 snapshots
    np.testing.assert_allclose(a[:, [2, 3, 4, 5, 7]], b[:, [2, 3, 4, 5, 7]], rtol=1e-12,
                               atol=1e-15)
    np.testing.assert_allclose(
        *(np.loadtxt(tmp_path / d / f"profiles_{tag}.csv", delimiter=",", skiprows=1)
          for d in ("from_run", "direct")), rtol=1e-12, atol=1e-15)
    ea, eb = (cavity_script.read_extrema(tmp_path / d / f"extrema_{tag}.csv")
              for d in ("from_run", "direct"))
    assert sorted(ea) == sorted(eb) == ["u_min", "v_max", "v_min"]
    for key in ea:
        np.testing.assert_allclose(ea[key], eb[key], rtol=1e-12, atol=1e-15)
    assert (tmp_path / "from_run" / f"where_{tag}.txt").read_text() == "CPU, 2 threads\n"


def test_a_run_started_from_a_coarser_one_names_it_beside_its_wall_time(tmp_path,
                                                                        cavity_script):
    """--from-run of a run made with --init-from: its history starts at the source's time
    (the interpolated state's deviation first), and where_<tag>.txt names the source and says
    its wall seconds are not included; for a chain of such starts, every link."""
    import tomllib
    lesph("run", "lid_driven_cavity", "--set", "scheme=ql_delta_les", "--set",
          "lid_driven_cavity.L_dx=8", "--set", "time.t_end=1", "--set", "numerics.threads=1",
          "--out", "COARSE", "--quiet", cwd=tmp_path)
    lesph("run", "lid_driven_cavity", "--set", "scheme=ql_delta_les", "--set",
          "lid_driven_cavity.L_dx=12", "--set", "time.t_end=1.5", "--set", "numerics.threads=1",
          "--init-from", "COARSE", "--out", "FINE", "--quiet", cwd=tmp_path)
    cavity_script.from_run(tmp_path / "FINE", tmp_path / "data")
    d = np.loadtxt(tmp_path / "data" / "ql_delta_les_Re100_12.csv", delimiter=",",
                   skiprows=1, ndmin=2)
    assert d[:, 0].tolist() == [1.0, 1.5] and d[0, 1] == 0
    wall = tomllib.loads((tmp_path / "FINE" / "initial_state.toml").read_text())["source"]
    assert (tmp_path / "data" / "where_ql_delta_les_Re100_12.txt").read_text() == (
        f"CPU, 1 thread; from L/dx = 8 at tU/L = 1 (--init-from), whose "
        f"{wall['wall_s']:.0f} s are not included\n")
    # a chain: a run started from FINE names both starts and both sources' seconds
    lesph("run", "lid_driven_cavity", "--set", "scheme=ql_delta_les", "--set",
          "lid_driven_cavity.L_dx=16", "--set", "time.t_end=1.75", "--set",
          "numerics.threads=1", "--init-from", "FINE", "--out", "FINER", "--quiet",
          cwd=tmp_path)
    cavity_script.from_run(tmp_path / "FINER", tmp_path / "data")
    wall_fine = tomllib.loads((tmp_path / "FINER" / "initial_state.toml").read_text())["source"]
    assert (tmp_path / "data" / "where_ql_delta_les_Re100_16.txt").read_text() == (
        f"CPU, 1 thread; from L/dx = 12 at tU/L = 1.5, itself from L/dx = 8 at tU/L = 1 "
        f"(--init-from), whose {wall_fine['wall_s']:.0f} + {wall['wall_s']:.0f} s are not "
        f"included\n")
