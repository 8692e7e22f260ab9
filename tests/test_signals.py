"""SIGTERM and SIGINT stop a run at a step boundary with a checkpoint; a restart then continues
bitwise-identically to a run that was never stopped (lesph.stop); in one process and on 2 MPI
ranks (the signal sent to mpiexec, which forwards it to every rank)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lesph import io as lio
from parallel.mpirun import differences, lesph_cmd

# long enough (a few seconds) to be stopped in the middle; snapshots and checkpoints on time
ARGS = ["taylor_green", "--set", "scheme=delta_sph", "--set", "taylor_green.L_dx=40",
        "--set", "taylor_green.start=lattice", "--set", "time.t_end=3", "--set",
        "output.snapshot_every=0.5", "--set", "output.checkpoint_every=1", "--quiet"]
TIMEOUT = 300


def lesph(*args, ranks=0):
    return lesph_cmd(ranks, *args)


def final_state(run: Path) -> dict:
    arrays, attrs = lio.read_checkpoint(sorted((run / "checkpoints").glob("ckpt_*.h5"))[-1])
    return arrays | {"t": attrs["t"], "step": attrs["step"]}


def assert_same_run(a: Path, b: Path) -> None:
    """Final state (particles by id) and time series bitwise equal."""
    d = differences(a, b)
    assert all(v == 0.0 for v in d.values()), d


def rows(run: Path) -> int:
    try:
        return len((run / "timeseries.csv").read_text().splitlines()) - 1
    except OSError:
        return 0


def stopped_run(tmp: Path, name: str, sig, cwd, ranks=0) -> tuple[subprocess.Popen, Path]:
    """Start the run (on ``ranks`` MPI ranks, 0: one plain process) and send ``sig`` once it
    has written some steps of its series."""
    run = tmp / name
    more = ["--set", "numerics.threads=1"] if ranks else []
    p = subprocess.Popen(lesph("run", *ARGS, *more, "--out", run, ranks=ranks), cwd=cwd,
                         stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    # the series is written with the first snapshot, then at t = 0.5; stop after that
    while rows(run) < 3 and p.poll() is None and time.time() - t0 < TIMEOUT:
        time.sleep(0.05)
    assert p.poll() is None, "the run ended before it could be stopped"
    p.send_signal(sig)
    return p, run


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("signals")
    r = subprocess.run(lesph("run", *ARGS, "--out", tmp / "full"), cwd=tmp, capture_output=True,
                       text=True, timeout=TIMEOUT)
    assert r.returncode == 0, r.stderr
    return tmp / "full"


# each signal once in the default run, alone and under MPI; the other pairs under -m slow (CI
# time)
@pytest.mark.parametrize("sig, status, ranks", [
    (signal.SIGTERM, 143, 2), (signal.SIGINT, 130, 0),
    pytest.param(signal.SIGTERM, 143, 0, marks=pytest.mark.slow),
    pytest.param(signal.SIGINT, 130, 2, marks=pytest.mark.slow)])
def test_signal_checkpoints_exits_and_restart_is_bitwise(uninterrupted, tmp_path, sig, status,
                                                         ranks):
    p, run = stopped_run(tmp_path, "cut", sig, tmp_path, ranks)
    _, err = p.communicate(timeout=TIMEOUT)
    assert p.returncode == status, err
    lines = [ln for ln in err.splitlines() if ln.startswith("lesph: error:")]
    assert len(lines) == 1 and "stopped by SIG" in lines[0] and "--restart" in lines[0], err
    assert "Traceback" not in err
    stopped_at = final_state(run)
    assert 0 < stopped_at["t"] < 3.0
    r = subprocess.run(lesph("run", "--restart", run, "--quiet", ranks=ranks), cwd=tmp_path,
                       capture_output=True, text=True, timeout=TIMEOUT)
    assert r.returncode == 0, r.stderr
    assert_same_run(uninterrupted, run)


def rank_processes(launcher: int, run: Path) -> list[int]:
    """PIDs of the lesph ranks of an MPI run (the processes running it, not mpiexec)."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit() and int(d.name) != launcher:
            try:
                cmd = (d / "cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            if b"lesph" in cmd and str(run).encode() in cmd and not any(
                    b"mpiexec" in c for c in cmd[:1]):
                out.append(int(d.name))
    return sorted(out)


def test_sigterm_to_one_rank_stops_every_rank_at_the_same_step(uninterrupted, tmp_path):
    """A signal to one rank alone (a batch system signalling one process): the flag is reduced
    over the ranks after every step, so both stop, checkpoint and exit 143 together."""
    run = tmp_path / "cut"
    p = subprocess.Popen(lesph("run", *ARGS, "--set", "numerics.threads=1", "--out", run,
                               ranks=2), cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while rows(run) < 3 and p.poll() is None and time.time() - t0 < TIMEOUT:
        time.sleep(0.05)
    ranks = rank_processes(p.pid, run)
    assert len(ranks) == 2, ranks
    os.kill(ranks[-1], signal.SIGTERM)
    _, err = p.communicate(timeout=TIMEOUT)
    assert p.returncode == 143, err
    assert "Traceback" not in err
    r = subprocess.run(lesph("run", "--restart", run, "--quiet", ranks=2), cwd=tmp_path,
                       capture_output=True, text=True, timeout=TIMEOUT)
    assert r.returncode == 0, r.stderr
    assert_same_run(uninterrupted, run)


def test_two_signals_to_one_rank_end_every_rank(tmp_path):
    """The second signal stops at once; under MPI that rank ends every rank (MPI_Abort) rather
    than leaving the others waiting for it.  Steps of 90 000 particles take long enough for
    the second signal to arrive during one."""
    run = tmp_path / "cut"
    args = ["taylor_green", "--set", "scheme=delta_sph", "--set", "taylor_green.L_dx=300",
            "--set", "taylor_green.start=lattice", "--set", "time.t_end=3", "--set",
            "numerics.threads=1", "--quiet"]
    p = subprocess.Popen(lesph("run", *args, "--out", run, ranks=2), cwd=tmp_path,
                         stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while rows(run) < 1 and p.poll() is None and time.time() - t0 < TIMEOUT:
        time.sleep(0.05)
    time.sleep(1.0)
    ranks = rank_processes(p.pid, run)
    assert len(ranks) == 2, ranks
    os.kill(ranks[-1], signal.SIGTERM)
    time.sleep(0.05)
    os.kill(ranks[-1], signal.SIGTERM)
    _, err = p.communicate(timeout=60)          # not a hang
    assert p.returncode == 143, err
    assert "Traceback" not in err
    for ck in (run / "checkpoints").glob("ckpt_*.h5"):
        lio.read_checkpoint(ck)


def test_second_signal_stops_at_once_and_leaves_whole_files(tmp_path):
    p, run = stopped_run(tmp_path, "cut", signal.SIGINT, tmp_path)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=TIMEOUT)
    assert p.returncode == 130, err
    assert "Traceback" not in err
    for ck in (run / "checkpoints").glob("ckpt_*.h5"):
        lio.read_checkpoint(ck)          # whole and verified, or this raises
    assert not [q for q in run.rglob("*") if ".tmp-" in q.name]


def test_wall_clock_checkpoints(tmp_path):
    """output.checkpoint_every_wall = 0.2 s writes checkpoints between the time-scheduled ones."""
    args = ARGS[:-5] + ["--set", "output.checkpoint_every=0", "--set",
                        "output.checkpoint_every_wall=0.2", "--set",
                        "output.checkpoint_keep=100", "--quiet"]
    r = subprocess.run(lesph("run", *args, "--out", tmp_path / "w"), cwd=tmp_path,
                       capture_output=True, text=True, timeout=TIMEOUT)
    assert r.returncode == 0, r.stderr
    steps = sorted(int(c.stem.split("_")[1]) for c in (tmp_path / "w/checkpoints").glob("*.h5"))
    final = steps[-1]
    # without the wall clock there would be only the final checkpoint (checkpoint_every = 0)
    assert len(steps) >= 3 and final > steps[-2] > 0, steps
