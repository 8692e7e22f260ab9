"""lesph run compiles its kernels in a child process first, so that a run on a cold kernel cache
is bitwise the same as one on a warm cache (docs/numerics.md, "Reproducibility")."""

import os
import subprocess
import sys

import numpy as np

from lesph import io, warm
from lesph.runconfig import resolve

ARGS = ["run", "--set", "scheme=sps", "--set", "taylor_green.start=lattice", "--set",
        "taylor_green.L_dx=20", "--set", "time.t_end=0.05", "--quiet"]


def final_state(run):
    arrays, _ = io.read_checkpoint(sorted((run / "checkpoints").glob("ckpt_*.h5"))[-1])
    return arrays


def test_cold_cache_run_equals_warm_cache_run(tmp_path):
    """Without the child (measured: sps, this case, 10 steps) the two runs differ by 1e-15 in u:
    the compiling process runs another copy of its parallel loops than the cached one."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    for k in (1, 2):
        r = subprocess.run([sys.executable, "-m", "lesph", *ARGS, "--out", str(tmp_path / f"r{k}")],
                           env=env, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
    assert list((tmp_path / "numba").rglob("lesph-warm-*")), "the child did not run"
    a, b = final_state(tmp_path / "r1"), final_state(tmp_path / "r2")
    for k in ("x", "u", "rho"):
        assert np.array_equal(a[k], b[k]), k


def test_small_configuration():
    p = resolve({"scheme": "sps", "sps": {"shepard_every": 40},
                 "taylor_green": {"L_dx": 400, "Re": 1e3}, "numerics": {"threads": 2}})
    s = warm.small(p)
    assert s["taylor_green"]["L_dx"] == 16 and s["taylor_green"]["Re"] == 1e3
    assert s["time"]["max_steps"] == 1 and s["numerics"]["threads"] == 1
    assert s["sps"]["shepard_every"] == 1 and p["sps"]["shepard_every"] == 40   # not changed
    assert warm.configuration(s) == warm.configuration(p) | {"sps": s["sps"]}
    q = resolve({"scheme": "sps", "taylor_green": {"L_dx": 50, "Re": 10.0}})
    assert warm.marker(q) == warm.marker(resolve({"scheme": "sps"}))   # run-time values only
    assert warm.marker(q) != warm.marker(resolve({"scheme": "delta_sph"}))
