"""The examples, written with the public case API only, smoke-run at tiny resolution (their
validations are in the tests of what they exercise and in validation/)."""

import subprocess
import sys
from pathlib import Path

import numpy as np

from lesph import io as lio

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def lesph(args, cwd):
    r = subprocess.run([sys.executable, "-m", "lesph", *map(str, args)], cwd=cwd,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return r


def test_a_numpy_particle_file_runs_as_the_built_in_3d_vortex(tmp_path):
    """examples/write_taylor_green_3d.py writes the 3D Taylor-Green vortex with NumPy;
    examples/particles_from_numpy.py runs it: bitwise the run of the built-in taylor_green_3d
    (same lattice, field, density and masses), series and state."""
    subprocess.run([sys.executable, EXAMPLES / "write_taylor_green_3d.py", "tg.npz",
                    "--L-dx", "16"], cwd=tmp_path, check=True, capture_output=True)
    common = ["--set", "numerics.threads=1", "--set", "time.max_steps=8", "--set",
              "output.snapshot_every=0", "--quiet"]
    lesph(["run", EXAMPLES / "particles_from_numpy.py", "--set", "particles_from_numpy.file=tg.npz",
           "--set", "particles_from_numpy.L_dx=16", *common, "--out", "file"], tmp_path)
    lesph(["run", "taylor_green_3d", "--set", "taylor_green_3d.L_dx=16", "--set",
           "taylor_green_3d.Re=100", *common, "--out", "built_in"], tmp_path)
    (ca, ra), (cb, rb) = (lio.read_csv(tmp_path / d / "timeseries.csv")
                          for d in ("file", "built_in"))
    keep = [c for c in ca if c != "wall_s"]
    assert set(cb) - set(ca) == {"E_TG"}           # the built-in case's probe
    assert [[r[ca.index(c)] for c in keep] for r in ra] == \
        [[r[cb.index(c)] for c in keep] for r in rb]
    a, b = (lio.read_checkpoint(sorted((tmp_path / d / "checkpoints").glob("*.h5"))[-1])[0]
            for d in ("file", "built_in"))
    for f in ("x", "u", "rho", "m", "id"):
        assert np.array_equal(a[f], b[f]), f
