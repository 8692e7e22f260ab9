"""MPI runs (``mpiexec -n 2`` and ``-n 3``, an uneven split): bitwise the same state and time
series as one process, restarts across rank counts, bad input ended on every rank with one
line.  See lesph.parallel.decomposition for why the results are bitwise."""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from parallel.mpirun import differences, final, lesph

# 60 steps of the seed's case at L/dx = 40 (1600 particles): several table rebuilds between
# stages and at least one migration; the time series at every step
DT = ["decaying_turbulence", "--set", "decaying_turbulence.L_dx=40", "--set",
      "numerics.threads=1", "--set", "output.series_every=1", "--set",
      "output.snapshot_every=0", "--quiet"]
# 3D with the Shepard filter: 5 cells per axis, so 3 ranks get blocks of 1 and 2 cells
TG3 = ["taylor_green_3d", "--set", "taylor_green_3d.L_dx=24", "--set", "scheme=sps", "--set",
       "sps.shepard_every=4", "--set", "numerics.threads=1", "--set", "time.max_steps=16",
       "--set", "output.series_every=1", "--quiet"]


# walls: the dam break (free surface in motion, ql_delta_les, and the probes: the front and the
# wall pressures), the duct (3D walls, delta_les), the cavity (the moving lid) and the channel
# (periodic in x, sps)
WALLS = {
    "dam_break": ["dam_break", "--set", "dam_break.H_dx=20", "--set",
             "scheme=ql_delta_les", "--set", "numerics.threads=1", "--set", "time.max_steps=40",
             "--set", "output.series_every=1", "--set", "output.snapshot_every=0", "--quiet"],
    "duct": ["duct", "--set", "duct.H_dx=8", "--set", "scheme=delta_les", "--set",
             "numerics.threads=1", "--set", "time.max_steps=10", "--set",
             "output.series_every=1", "--set", "output.snapshot_every=0", "--quiet"],
    "cavity": ["lid_driven_cavity", "--set", "lid_driven_cavity.L_dx=20", "--set",
               "scheme=ql_delta_les", "--set", "numerics.threads=1", "--set",
               "time.max_steps=20", "--set", "output.series_every=1", "--set",
               "output.snapshot_every=0", "--quiet"],
    # delta_sph with its shifting (the density-gradient pass that also gives du)
    "cavity_shifting": ["lid_driven_cavity", "--set", "lid_driven_cavity.L_dx=20", "--set",
                        "scheme=delta_sph", "--set", "delta_sph.shifting=true", "--set",
                        "numerics.threads=1", "--set", "time.max_steps=20", "--set",
                        "output.series_every=1", "--set", "output.snapshot_every=0", "--quiet"],
    # the settling of a still tank (lesph.settle: kinetic damping decided on global sums)
    "tank": ["hydrostatic_tank", "--set", "hydrostatic_tank.H_dx=16", "--set",
             "hydrostatic_tank.settle_steps=30", "--set", "scheme=delta_sph", "--set",
             "numerics.threads=1", "--set", "time.max_steps=10", "--set",
             "output.series_every=1", "--set", "output.snapshot_every=0", "--quiet"],
    "channel": ["poiseuille", "--set", "poiseuille.H_dx=24", "--set", "poiseuille.length_dx=32",
                "--set", "scheme=sps", "--set", "numerics.threads=1", "--set",
                "time.max_steps=40", "--set", "output.series_every=1", "--set",
                "output.snapshot_every=0", "--quiet"],
}


def run(ranks, args, out: Path, *more):
    r = lesph(ranks, "run", *args, *more, "--out", out)
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("serial")
    return {"dt": run(0, DT, tmp / "dt", "--set", "time.max_steps=60"),
            "tg3": run(0, TG3, tmp / "tg3")}


@pytest.mark.parametrize("ranks", [2, 3])
def test_decaying_turbulence_is_bitwise_on_any_rank_count(serial, tmp_path, ranks):
    out = run(ranks, DT, tmp_path / "r", "--set", "time.max_steps=60")
    _, attrs = final(out)
    assert attrs["mpi_ranks"] == ranks and attrs["migrations"] >= 1
    d = differences(serial["dt"], out)
    assert all(v == 0.0 for v in d.values()), d
    # the last snapshot: one .pvtp of one piece per rank, the serial .vtp's particles and fields
    a, b = last_snapshot(serial["dt"]), last_snapshot(out)
    assert sorted(a) == sorted(b) and a["id"].tolist() == list(range(1600))
    for k in a:
        assert a[k].tobytes() == b[k].tobytes(), k


def last_snapshot(run: Path) -> dict:
    """The last snapshot's fields, particles in id order."""
    from lesph import io as lio
    rel = lio.PVDIndex(run / "particles.pvd").entries[-1][1]
    pts, data = lio.read_vtp(run / rel)
    order = np.argsort(data["id"])
    return {k: np.ascontiguousarray(v[..., order]) for k, v in (data | {"points": pts}).items()}


@pytest.mark.parametrize("name, key, res", [
    ("shear_wave", "L_dx", 40), ("cylinder_array", "L_dx", 24), ("taylor_couette", "gap_dx", 12),
    # a translating body crossing the blocks: under -m slow (the turning one covers the
    # motion terms; CI time)
    pytest.param("stokes_second", "H_dx", 20, marks=pytest.mark.slow)])
def test_a_case_file_is_bitwise_on_two_ranks(tmp_path, name, key, res):
    """A user's case file (examples/shear_wave.py; examples/cylinder_array.py, an obstacle's
    wall particles with their normals and its force probe; examples/taylor_couette.py, a
    turning body whose particles cross the ranks' blocks, its moment and velocity probes;
    examples/stokes_second.py, a translating wall): on 2 ranks, the serial state and time
    series bitwise; each rank loads the file, rank 0 records it."""
    args = [Path(__file__).resolve().parents[2] / "examples" / f"{name}.py", "--set",
            f"{name}.{key}={res}", "--set", "numerics.threads=1", "--set", "time.max_steps=15",
            "--set", "output.snapshot_every=0", "--quiet"]
    ref = run(0, args, tmp_path / "serial")
    out = run(2, args, tmp_path / "r2")
    d = differences(ref, out)
    assert all(v == 0.0 for v in d.values()), d
    assert (out / "case" / f"{name}.py").read_bytes() == Path(args[0]).read_bytes()


@pytest.mark.parametrize("case", sorted(WALLS))
def test_wall_cases_are_bitwise_on_two_ranks(tmp_path, case):
    """Walls (their extrapolated state crosses rank boundaries through the halo), gravity, the
    free-surface passes and the settling of a still tank: on 2 ranks, the serial state and
    time series bitwise."""
    ref = run(0, WALLS[case], tmp_path / "serial")
    d = differences(ref, run(2, WALLS[case], tmp_path / "r2"))
    assert all(v == 0.0 for v in d.values()), d


def test_a_run_initialised_from_another_is_bitwise_on_two_ranks(tmp_path):
    """--init-from (rank 0 reads the source and interpolates, then deals the particles): the
    serial state and time series bitwise on 2 ranks; a source of another geometry ends every
    rank with one line and writes nothing."""
    src = run(0, WALLS["cavity"] + ["--set", "lid_driven_cavity.L_dx=12"], tmp_path / "src")
    fine = WALLS["cavity"] + ["--set", "time.max_steps=10", "--init-from", src]
    d = differences(run(0, fine, tmp_path / "serial"), run(2, fine, tmp_path / "r2"))
    assert all(v == 0.0 for v in d.values()), d
    t0 = time.time()
    r = lesph(2, "run", *fine, "--set", "lid_driven_cavity.L=2.0", "--out", tmp_path / "bad",
              timeout=60)
    assert "not the same geometry" in one_line_on_every_rank(r, t0, limit=30.0)
    assert not (tmp_path / "bad").exists()


@pytest.mark.parametrize("ranks", [3])
def test_3d_sps_with_thin_blocks_is_bitwise(serial, tmp_path, ranks):
    d = differences(serial["tg3"], run(ranks, TG3, tmp_path / "r"))
    assert all(v == 0.0 for v in d.values()), d


def test_restart_across_rank_counts_3_2_1(serial, tmp_path):
    """20 steps on 3 ranks, 20 more on 2, the last 20 in one process: the 60-step serial run."""
    out = run(3, DT, tmp_path / "r", "--set", "time.max_steps=20")
    for ranks, steps in ((2, 40), (0, 60)):
        r = lesph(ranks, "run", "--restart", out, "--set", f"time.max_steps={steps}", "--quiet")
        assert r.returncode == 0, r.stderr
    d = differences(serial["dt"], out)
    assert all(v == 0.0 for v in d.values()), d


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("small")
    return run(2, DT, tmp / "r", "--set", "time.max_steps=3")


def one_line_on_every_rank(r, started: float, code: int = 2, limit: float = 10.0) -> str:
    assert time.time() - started < limit, f"took more than {limit} s"
    assert r.returncode == code, r.stderr
    assert "Traceback" not in r.stderr, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("lesph: error:")]
    assert len(lines) == 1, r.stderr
    return lines[0]


def test_bad_inputs_end_every_rank_with_one_line(small_run, tmp_path):
    t0 = time.time()
    r = lesph(2, "run", *DT, "--set", "numerics.no_such_key=1", "--out", tmp_path / "a",
              timeout=60)
    assert "no_such_key" in one_line_on_every_rank(r, t0)
    t0 = time.time()
    r = lesph(2, "run", "--restart", tmp_path / "missing", timeout=60)
    assert "does not exist" in one_line_on_every_rank(r, t0)
    bad = tmp_path / "corrupt"
    shutil.copytree(small_run, bad)
    for ck in (bad / "checkpoints").glob("*.h5"):
        data = bytearray(ck.read_bytes())
        data[len(data) // 2] ^= 0xFF              # one flipped byte inside a dataset
        ck.write_bytes(bytes(data))
    t0 = time.time()
    r = lesph(2, "run", "--restart", bad, "--set", "time.max_steps=6", "--quiet", timeout=60)
    line = one_line_on_every_rank(r, t0)
    assert "no readable checkpoint" in line


def test_blow_up_ends_every_rank_with_one_line_and_keeps_the_checkpoint(tmp_path):
    """The run of test_cli's blow-up test (a fixed dt far too large) on 2 ranks."""
    from lesph import io as lio
    t0 = time.time()
    r = lesph(2, "run", "taylor_green", "--set", "taylor_green.L_dx=16", "--set", "time.dt=0.05",
              "--set", "time.t_end=1", "--set", "output.checkpoint_every_steps=1", "--set",
              "numerics.threads=1", "--quiet", "--out", tmp_path / "r", timeout=120)
    line = one_line_on_every_rank(r, t0, code=3, limit=60.0)
    assert "blow-up at t = " in line and "checkpoint" in line, line
    cks = sorted((tmp_path / "r" / "checkpoints").glob("ckpt_*.h5"))
    assert cks
    lio.read_checkpoint(cks[-1])
    pts, data = lio.read_vtp(tmp_path / "r" / "blowup.vtp")
    assert pts.shape == (3, 256) and sorted(data["id"].tolist()) == list(range(256))


@pytest.mark.slow            # compiles every kernel of a run in a fresh cache: 85 s of CI
def test_cold_cache_mpi_run_compiles_in_a_plain_child_and_equals_a_warm_run(tmp_path):
    """The kernels are compiled by one child process without MPI's launch variables (which
    would make it try to join the job and fail), so the ranks load cached code: a run on a
    cold cache is bitwise one on a warm cache (docs/numerics.md, "Reproducibility")."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    args = ["taylor_green", "--set", "scheme=sps", "--set", "taylor_green.L_dx=20", "--set",
            "taylor_green.start=lattice", "--set", "time.t_end=0.05", "--set",
            "numerics.threads=1", "--quiet"]
    first = lesph(2, "run", *args, "--out", tmp_path / "cold", env=env)
    assert first.returncode == 0, first.stderr
    assert list((tmp_path / "numba").rglob("lesph-warm-*")), "the child did not run"
    second = lesph(2, "run", *args, "--out", tmp_path / "warm", env=env)
    assert second.returncode == 0 and "compiling" not in second.stderr, second.stderr
    d = differences(tmp_path / "cold", tmp_path / "warm")
    assert all(v == 0.0 for v in d.values()), d
