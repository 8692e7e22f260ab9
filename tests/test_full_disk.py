"""A full disk at each of the three writers (snapshot, checkpoint, time series) ends the run with
one line naming the file, exit status 4, no partial file under a final name, and the previous
files intact (lesph.rundir.OutputError).  The failure is injected into the atomic writer's file
object (the write after the first N bytes raises ENOSPC, as a full disk does), and once for real
on a 3 MB tmpfs where this machine allows mounting one."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from lesph import io as lio

TIMEOUT = 300
ARGS = ["taylor_green", "--set", "scheme=delta_sph", "--set", "taylor_green.L_dx=20",
        "--set", "taylor_green.start=lattice", "--set", "time.t_end=0.2", "--set",
        "output.snapshot_every=0.05", "--set", "output.checkpoint_every=0.05", "--set",
        "output.checkpoint_keep=10", "--quiet"]

# lesph.cli.main with the atomic writer's files failing (ENOSPC after 1000 bytes) from the
# FAIL_AT-th file whose name ends with SUFFIX on
INJECT = r"""
import builtins, errno, io, os, sys
import lesph.io.atomic as atomic
suffix, fail_at = sys.argv[1], int(sys.argv[2])
seen = [0]
class Full(io.FileIO):
    written = 0
    def write(self, b):
        if self.written + len(b) > 1000:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        self.written += len(b)
        return super().write(b)
def fake_open(path, mode="r", *a, **k):
    final = os.path.basename(path).split(".tmp-")[0][1:]
    if final.endswith(suffix):
        seen[0] += 1
        if seen[0] >= fail_at:
            return io.BufferedRandom(Full(path, "w+"))
    return builtins.open(path, mode, *a, **k)
atomic.open = fake_open
from lesph.cli import main
sys.exit(main(sys.argv[3:]))
"""


def readable(run: Path) -> tuple[int, int]:
    """Check every file under a final name reads back; (snapshots, checkpoints)."""
    assert not [p for p in run.rglob("*") if ".tmp-" in p.name]
    snaps = sorted((run / "particles").glob("*.vtp"))
    for s in snaps:
        lio.read_vtp(s)
    cks = sorted((run / "checkpoints").glob("*.h5"))
    for c in cks:
        lio.read_checkpoint(c)
    if (run / "timeseries.csv").exists():
        lio.read_csv(run / "timeseries.csv")
    lio.PVDIndex(run / "particles.pvd")
    return len(snaps), len(cks)


def one_line(r, name: str) -> str:
    assert r.returncode == 4, r.stderr
    assert "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("lesph: error:")]
    assert len(lines) == 1, r.stderr
    assert f"cannot write " in lines[0] and name in lines[0], lines[0]
    assert "No space left on device" in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("suffix, fail_at, name", [
    (".vtp", 3, "snap_00002.vtp"),          # the third snapshot
    (".h5", 2, "ckpt_"),                    # the second checkpoint
    (".csv", 3, "timeseries.csv"),          # the third write of the series
])
def test_enospc_at_each_writer(tmp_path, suffix, fail_at, name):
    run = tmp_path / "run"
    r = subprocess.run([sys.executable, "-c", INJECT, suffix, str(fail_at), "run", *ARGS,
                        "--out", str(run)], cwd=tmp_path, capture_output=True, text=True,
                       timeout=TIMEOUT)
    one_line(r, name)
    snaps, cks = readable(run)
    assert snaps >= 1
    if suffix == ".h5":
        assert cks == 1               # the first is intact, the second never appeared
    if suffix == ".vtp":
        assert snaps == 2


def can_mount_tmpfs(where: Path) -> bool:
    if os.geteuid() != 0:
        return False
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=3m", "tmpfs", str(where)],
                       capture_output=True)
    return r.returncode == 0


def test_real_full_filesystem(tmp_path):
    """On a real 3 MB filesystem: the issue's reproduction (L/dx = 60, snapshots every 0.02:
    about 80 MB) is refused before anything is written (exit 2, one line); a run whose outputs
    fit (L/dx = 24) but whose disk is filled behind its back once its first snapshot is out
    ends at its next write with one line, exit 4, and every file it left readable."""
    import time
    mnt = tmp_path / "small"
    mnt.mkdir()
    if not can_mount_tmpfs(mnt):
        pytest.skip("cannot mount a tmpfs here (not root); the injected tests cover the writers")
    try:
        r = subprocess.run([sys.executable, "-m", "lesph", "run", "taylor_green", "--set",
                            "taylor_green.L_dx=60", "--set", "output.snapshot_every=0.02",
                            "--set", "output.checkpoint_every=0.1", "--quiet", "--out",
                            str(mnt / "run")], cwd=tmp_path, capture_output=True, text=True,
                           timeout=TIMEOUT)
        assert r.returncode == 2, r.stderr
        errors = [ln for ln in r.stderr.splitlines() if ln.startswith("lesph: error:")]
        assert len(errors) == 1 and "would take about" in errors[0] and "free" in errors[0]
        assert "Traceback" not in r.stderr and list(mnt.iterdir()) == []
        run = mnt / "run"
        p = subprocess.Popen([sys.executable, "-m", "lesph", "run", "taylor_green", "--set",
                              "taylor_green.L_dx=24", "--set", "taylor_green.start=lattice",
                              "--set", "scheme=delta_sph", "--set", "numerics.threads=1",
                              "--set", "time.t_end=0.5", "--set", "output.snapshot_every=0.05",
                              "--set", "output.checkpoint_every=0.25", "--quiet", "--out",
                              str(run)], cwd=tmp_path, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + TIMEOUT
        while not (run / "particles" / "snap_00000.vtp").exists() and p.poll() is None:
            assert time.time() < deadline
            time.sleep(0.01)
        free = os.statvfs(mnt)
        with open(mnt / "filler", "wb") as f:        # all but 4 kB of what is left
            f.write(b"\0" * max(0, free.f_bavail * free.f_frsize - 4096))
        err = p.communicate(timeout=TIMEOUT)[1]
        one_line(subprocess.CompletedProcess(p.args, p.returncode, "", err), str(run))
        readable(run)
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)
