"""validation/lid_driven_cavity/gpu.sh, the cavity's GPU call, as a dry run on the numba-cuda
simulator (L/dx = 8, to tU/L = 1): its first run's history equals the CPU backend's of the same
run, it names its device, and the runs the budget leaves no time for say that they stopped or
did not start.  Slow (about 7 minutes):
``pytest -m slow``."""

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_cavity_gpu_script_dry_run_equals_the_cpu(tmp_path, cavity_script):
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1", OUT=str(tmp_path / "gpu"),
               LESPH_CAVITY_RES="8", LESPH_CAVITY_T_END="1", LESPH_GPU_BUDGET_S="400",
               PYTHON=sys.executable)
    r = subprocess.run(["bash", str(ROOT / "validation/lid_driven_cavity/gpu.sh")], env=env,
                       cwd=ROOT, capture_output=True, text=True, timeout=1200)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    data = tmp_path / "gpu" / "data"
    tag = "ql_delta_les_Re100_8"
    gpu = np.loadtxt(data / f"{tag}.csv", delimiter=",", skiprows=1, ndmin=2)
    assert gpu[:, 0].tolist() == [1.0]
    assert "simulator" in (data / f"where_{tag}.txt").read_text()
    # every run reached tU/L = 1, or was stopped by the budget or never started and said so
    for other in ("ql_delta_les_Re1000_8", "delta_sph+shifting_Re100_8",
                  "delta_sph+shifting_Re1000_8"):
        f = data / f"{other}.csv"
        done = f.exists() and np.loadtxt(f, delimiter=",", skiprows=1, ndmin=2)[-1, 0] == 1.0
        assert done or f"{other}: out of time" in r.stdout \
            or f"{other}: not started, out of time" in r.stdout, r.stdout

    cpu_dir = tmp_path / "cpu"
    assert cavity_script.run("ql_delta_les", 100.0, 8, 1.0, "cpu", math.inf, cpu_dir) == "done"
    cpu = np.loadtxt(cpu_dir / f"{tag}.csv", delimiter=",", skiprows=1, ndmin=2)
    assert cpu[0, 1] == gpu[0, 1]                               # the same step count
    # the four deviations from Ghia (columns 2-5) and the depth outside (7); the simulator runs
    # the bodies without fast-math, the CPU with it: round-off apart, not bitwise
    np.testing.assert_allclose(gpu[0, [2, 3, 4, 5, 7]], cpu[0, [2, 3, 4, 5, 7]],
                               rtol=1e-9, atol=1e-12)
    assert (cpu_dir / f"where_{tag}.txt").read_text().startswith("CPU, ")
    prof_g = np.loadtxt(data / f"profiles_{tag}.csv", delimiter=",", skiprows=1)
    prof_c = np.loadtxt(cpu_dir / f"profiles_{tag}.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(prof_g, prof_c, rtol=1e-9, atol=1e-12)
