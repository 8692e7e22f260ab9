"""The price of a run against the run: its steps, its snapshots' and checkpoints' disk, and the
dry run that writes nothing."""

import subprocess
import sys

import pytest

from lesph import pricing
from lesph.app import start
from lesph.rundir import RunDir
from lesph.runconfig import resolve


def test_events_and_snapshot_count():
    assert pricing.events(0.0, 5.0, 0.5) == 10 and pricing.events(0.0, 1.0, 0.0) == 0
    assert pricing.events(1.0, 2.0, 0.3) == 3                 # 1.2, 1.5, 1.8
    assert pricing.snapshot_count(0.0, 5.0, 0.5) == 11        # t = 0, 0.5, ..., 5
    assert pricing.snapshot_count(0.0, 0.3, 0.2) == 3         # 0, 0.2 and the last, 0.3
    assert pricing.snapshot_count(0.0, 1.0, 0.0) == 2         # first and last


@pytest.mark.parametrize("case, extra", [
    ("taylor_green", {"taylor_green": {"L_dx": 40, "start": "lattice"}}),
    ("dam_break", {"dam_break": {"H_dx": 12}, "time": {"t_end": 0.05}}),
    ("taylor_green", {"taylor_green": {"L_dx": 40, "start": "lattice"}, "precision": "float32"}),
])
def test_the_price_matches_the_run(tmp_path, case, extra):
    """The estimated steps within 5 % of the run's (dt changes a little as the flow decays or
    accelerates), the snapshot count exactly and their size within 0.5 % (float64 and float32
    snapshots), the checkpoint estimate an upper bound within 30 %."""
    extra = dict(extra)
    output = {"snapshot_every": 0.01, "checkpoint_every": 0.02,
              "snapshot_precision": extra.pop("precision", "float64")}
    raw = {"case": case, "scheme": "delta_sph", "numerics": {"threads": 1}, "output": output,
           **extra}
    raw.setdefault("time", {})["t_end"] = raw.get("time", {}).get("t_end", 0.05)
    params = resolve(raw)
    p = pricing.price(params)
    assert p.step_s is not None and p.step_s > 0 and p.threads == 1
    sim = start(params, tmp_path / "run", progress=False)
    assert abs(p.steps - sim.step_count) <= 0.05 * sim.step_count + 1, (p.steps, sim.step_count)
    snaps = sorted((tmp_path / "run" / "particles").glob("*.vtp"))
    assert len(snaps) == p.outputs.snapshots
    for s in snaps:
        assert abs(s.stat().st_size / p.outputs.snapshot_bytes - 1) < 5e-3
    ck = RunDir(tmp_path / "run").checkpoint_paths()[-1].stat().st_size
    assert ck <= p.outputs.checkpoint_bytes <= 1.3 * ck + 70_000


def test_dry_run_prints_the_price_and_writes_nothing(tmp_path):
    r = subprocess.run([sys.executable, "-m", "lesph", "run", "taylor_green", "--set",
                        "taylor_green.L_dx=32", "--set", "taylor_green.start=lattice",
                        "--set", "time.t_end=0.05", "--set", "numerics.threads=1",
                        "--dry-run", "--quiet"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    line = r.stdout.strip()
    assert line.startswith("lesph: taylor_green with ql_delta_les: 1024 particles, dt = ")
    assert "calibrated on 3 steps of this run" in line and "fits in the" in line
    assert list(tmp_path.iterdir()) == []
