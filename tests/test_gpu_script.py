"""benchmarks/gpu/run.sh completes as a dry run on the numba-cuda simulator (tiny sizes), with
every part ok and its summary written: the script a GPU session runs is exercised line by line
without a GPU.  Slow (about 4 minutes): ``pytest -m slow``."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_gpu_script_dry_run(tmp_path):
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1", OUT=str(tmp_path),
               LESPH_GPU_BUDGET_S="1200", PYTHON=sys.executable)
    r = subprocess.run(["bash", str(ROOT / "benchmarks/gpu/run.sh")], env=env, cwd=ROOT,
                       capture_output=True, text=True, timeout=1800)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    res = json.loads((tmp_path / "results.json").read_text())
    assert res["simulator"] is True
    assert set(res["parts"]) == {"device", "bench", "checks", "cpu_ratio", "decaying"}
    assert all(p["ok"] for p in res["parts"].values())
    assert res["parts"]["checks"]["passed"]
    assert all("N" in p for p in res["parts"]["bench"]["points"])
    assert res["parts"]["decaying"]["reached_t_end"]
    assert "## ql_delta_les, float64" in (tmp_path / "summary.md").read_text()
