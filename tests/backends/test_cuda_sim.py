"""The CUDA backend on the numba-cuda simulator: ``tests/backends/cuda_checks.py`` in a child
process with NUMBA_ENABLE_CUDASIM=1 (the simulator replaces numba.cuda for the whole process,
so it cannot share this one, whose numba.cuda compiles real PTX).

The child checks, on tiny cases: the cell sort and neighbour table equal the CPU's exactly; the
reductions; one right-hand side of every scheme in 2D and of ql_delta_les in 3D against the CPU
backend and the dense NumPy references (1e-12); 5-step runs of ql_delta_les and sps in 2D
against the CPU (1e-11, every time-series column); a dam break (walls, gravity, free surface);
a restart bitwise equal to an uninterrupted run.  The slow variant (``pytest -m slow``) adds
the 3D right-hand side of the other three schemes, the 3D run of ql_delta_les, the runs of
delta_les and delta_sph, two runs bitwise equal and the case files.  ``pytest -s`` prints the
parity table.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from lesph.backends import cuda

HERE = Path(__file__).resolve().parent
ok, why = cuda.available()
needs_cuda = pytest.mark.skipif(not ok, reason=f"numba-cuda is not installed ({why}); "
                                "pip install -e '.[test]' installs it")


def run_checks(tmp_path, markers: str) -> list[dict]:
    report = tmp_path / "parity.jsonl"
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1", LESPH_CUDA_REPORT=str(report))
    env.pop("LESPH_CUDA_CHECKS", None)
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                        "-o", f"addopts=-m '{markers}'", str(HERE / "cuda_checks.py")],
                       cwd=HERE.parent, env=env, capture_output=True, text=True, timeout=1800)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-2000:]
    rows = [json.loads(line) for line in report.read_text().splitlines()]
    worst: dict = {}
    for row in rows:
        if "rel" in row:
            k = (row["check"], row["scheme"], row["dim"])
            if row["rel"] >= worst.get(k, (-1.0, ""))[0]:
                worst[k] = (row["rel"], row["output"])
    print("\nCUDA backend (simulator) against the CPU backend and the dense references:")
    for (check, scheme, dim), (v, out) in sorted(worst.items()):
        print(f"  {check:<26} {scheme:<13} {dim}D  worst {v:.1e} ({out})")
    assert {"cell sort and table", "one RHS, CUDA vs CPU", "one RHS, CUDA vs dense",
            "restart", "dam_break, 2 steps, CUDA vs CPU"} <= {row["check"] for row in rows}
    return [k for k in worst if k[0] == "one RHS, CUDA vs CPU"]


@needs_cuda
def test_cuda_backend_on_the_simulator(tmp_path):
    rhs = run_checks(tmp_path, "not slow")
    assert sorted(k[1:] for k in rhs) == sorted(
        [(s, 2) for s in ("ql_delta_les", "delta_les", "delta_sph", "sps")]
        + [("ql_delta_les", 3)])


@needs_cuda
@pytest.mark.slow
def test_cuda_backend_on_the_simulator_every_scheme_in_3d(tmp_path):
    rhs = run_checks(tmp_path, "")
    assert len(set(k[1:] for k in rhs)) == 9   # 4 schemes x 2D/3D, delta_sph+shifting 2D
