"""End-to-end tests of the ``lesph`` command line, run as a subprocess.

Every run is tiny (Taylor-Green, L/dx = 16 or 20, two or three steps); most of the time is the
start-up of each fresh Python process (importing Numba, loading its on-disk cache).
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from lesph import io as lio

TIMEOUT = 300
# C_a pinned: the tests count on two steps to t_end = 0.01 at L/dx = 20
TINY = ["--set", "scheme=delta_sph", "--set", "taylor_green.L_dx=20", "--set",
        "taylor_green.start=lattice", "--set", "time.t_end=0.01", "--set",
        "time.cfl_acoustic=1.0", "--quiet"]
EXIT_USAGE, EXIT_BLOWUP, EXIT_KILLED = 2, 3, 86


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------


def run_cli(args, cwd, code: str | None = None) -> subprocess.CompletedProcess:
    """``python -m lesph ARGS`` (or ``python -c CODE ARGS``) in ``cwd``."""
    head = [sys.executable, "-m", "lesph"] if code is None else [sys.executable, "-c", code]
    return subprocess.run(head + [str(a) for a in args], cwd=cwd, capture_output=True,
                          text=True, timeout=TIMEOUT)


def describe(r: subprocess.CompletedProcess) -> str:
    return f"exit {r.returncode}\n--- stdout\n{r.stdout}\n--- stderr\n{r.stderr}"


def tree(root: Path) -> dict[str, str | None]:
    """Relative path -> sha256 of the bytes (None for a directory), for everything under root."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        out[rel] = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else None
    return out


def error_line(r: subprocess.CompletedProcess, code: int = EXIT_USAGE, *, alone: bool = True,
               has: tuple[str, ...] = ()) -> str:
    """Check r is a clean one-line failure with status ``code``; return its error line.

    ``alone``: stderr is that line, warnings and the note that kernels are being compiled only
    (no banner: a refused run never says it started; the disk check needs the compiled
    kernels).  Otherwise other lines are allowed, but only ``lesph: ...`` messages (the banner,
    warnings), never a traceback.
    """
    assert r.returncode == code, describe(r)
    assert "Traceback" not in r.stderr, describe(r)
    lines = r.stderr.splitlines()
    errors = [ln for ln in lines if ln.startswith("lesph: error:")]
    assert len(errors) == 1, describe(r)
    if alone:
        assert [ln for ln in lines if not ln.startswith(("lesph: warning:", "lesph: compiling"))
                ] == errors, describe(r)
    else:
        assert all(ln.startswith("lesph: ") for ln in lines), describe(r)
    for s in has:
        assert s in errors[0], f"{s!r} not in {errors[0]!r}"
    return errors[0]


def read_series(path: Path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [r for r in rows[1:] if r]


def check_whole(run_dir: Path) -> dict[str, int]:
    """Every file under its final name in run_dir is complete and readable (temporary
    ``.NAME.tmp-PID`` files of a killed writer are skipped); returns counts per suffix."""
    counts: dict[str, int] = {}
    for p in sorted(run_dir.rglob("*")):
        if not p.is_file() or ".tmp-" in p.name:
            continue
        counts[p.suffix] = counts.get(p.suffix, 0) + 1
        if p.suffix == ".vtp":
            pts, data = lio.read_vtp(p)
            assert pts.shape[0] == 3 and pts.shape[1] > 0 and "rho" in data, p
        elif p.suffix == ".pvd":
            for _, rel in lio.PVDIndex(p).entries:
                assert (p.parent / rel).is_file(), f"{p} lists missing {rel}"
        elif p.suffix == ".h5":
            arrays, attrs = lio.read_checkpoint(p)
            assert {"x", "u", "rho", "m", "id"} <= set(arrays) and "t" in attrs, p
        elif p.suffix == ".csv":
            lio.read_csv(p)
        elif p.suffix == ".toml":
            tomllib.loads(p.read_text())
        elif p.suffix == ".json":
            json.loads(p.read_text())
        else:
            raise AssertionError(f"unexpected file {p}")
    return counts


def ckpt_steps(run_dir: Path) -> list[int]:
    return sorted(int(p.stem.split("_")[1]) for p in (run_dir / "checkpoints").glob("ckpt_*.h5"))


@pytest.fixture(scope="session")
def base_run(tmp_path_factory):
    """One real tiny run (2 steps, a checkpoint after each): (run dir, completed process).
    Tests that modify it work on a copy."""
    cwd = tmp_path_factory.mktemp("base")
    r = run_cli(["run", "--out", "RUN", *TINY, "--set", "output.checkpoint_every_steps=1"], cwd)
    assert r.returncode == 0, describe(r)
    return cwd / "RUN", r


@pytest.fixture
def run_copy(base_run, tmp_path):
    d = tmp_path / "RUN"
    shutil.copytree(base_run[0], d)
    return d


# --------------------------------------------------------------------------
# 1. bad inputs: exit 2, one line, nothing written
# --------------------------------------------------------------------------

BAD_TOML = "case = \"taylor_green\"\n[taylor_green\nRe = 100\n"

# (id, CASE argument or None, further arguments, substrings of the error line, files to create
#  first).  The command is `lesph run [CASE] TINY... ARGS... --out OUT`, except for the restart
#  ids (RESTART_ARGS), whose arguments are given whole.
BAD_INPUTS = [
    ("unknown-key", None, ["--set", "taylor_green.Rey=5"], ["unknown key taylor_green.Rey"], {}),
    ("unknown-key-generic", None, ["--set", "time.t_stop=1"], ["unknown key time.t_stop"], {}),
    ("unknown-section", None, ["--set", "foo.bar=1"], ["unknown key 'foo'"], {}),
    ("unknown-top-level", None, ["--set", "foo=1"], ["unknown key 'foo'"], {}),
    ("section-not-table", None, ["--set", "taylor_green=3"],
     ["taylor_green", "expected a section"], {}),
    ("value-not-section", None, ["--set", "taylor_green.L_dx.a=3"], ["taylor_green.L_dx"], {}),
    ("type-int-abc", None, ["--set", "taylor_green.L_dx=abc"],
     ["taylor_green.L_dx", "expected an integer", "abc"], {}),
    ("type-int-float", None, ["--set", "taylor_green.L_dx=20.5"],
     ["taylor_green.L_dx", "expected an integer"], {}),
    ("type-float-bool", None, ["--set", "taylor_green.Re=true"],
     ["taylor_green.Re", "expected a number"], {}),
    ("type-bool-int", None, ["--set", "taylor_green.allow_high_mach=3"],
     ["taylor_green.allow_high_mach", "expected true or false"], {}),
    ("type-scheme-int", None, ["--set", "scheme=3"], ["scheme", "expected a scheme name"], {}),
    ("nan", None, ["--set", "taylor_green.Ma=nan"], ["taylor_green.Ma", "finite"], {}),
    ("resolution-negative", None, ["--set", "taylor_green.L_dx=-10"],
     ["taylor_green.L_dx", "must be >=", "-10"], {}),
    ("resolution-zero", None, ["--set", "taylor_green.L_dx=0"],
     ["taylor_green.L_dx", "must be >=", "got 0"], {}),
    ("resolution-too-small", None, ["--set", "taylor_green.L_dx=8"],
     ["taylor_green.L_dx", "must be >=", "three cells", "got 8"], {}),
    ("resolution-14-default-skin", None, ["--set", "taylor_green.L_dx=14"],
     ["taylor_green.L_dx", "must be >= 15", "numerics.neighbour_skin = 0.7", "got 14"], {}),
    ("resolution-too-small-for-skin", None, ["--set", "taylor_green.L_dx=20",
                                             "--set", "numerics.neighbour_skin=4"],
     ["taylor_green.L_dx", "must be >= 25", "got 20"], {}),
    ("resolution-too-large", None, ["--set", "taylor_green.L_dx=100000000"],
     ["taylor_green.L_dx", "must be <="], {}),
    ("huge-integer-for-float", None, ["--set", "taylor_green.Re=1" + "0" * 400],
     ["taylor_green.Re", "out of the floating-point range"], {}),
    ("box-too-small", None, ["--set", "taylor_green.L=1e-160"],
     ["taylor_green.L", "must be >="], {}),
    ("Re-zero", None, ["--set", "taylor_green.Re=0"], ["taylor_green.Re", "must be > 0"], {}),
    ("Re-negative", None, ["--set", "taylor_green.Re=-5"],
     ["taylor_green.Re", "must be > 0"], {}),
    ("t_end-zero", None, ["--set", "time.t_end=0"], ["time.t_end", "must be > 0"], {}),
    ("cells-odd", None, ["--set", "taylor_green.cells=3"], ["taylor_green.cells", "even"], {}),
    ("high-mach", None, ["--set", "taylor_green.Ma=0.2"],
     ["taylor_green.Ma", "0.2", "allow_high_mach"], {}),
    ("high-mach-explicit-false", None, ["--set", "taylor_green.Ma=0.2",
                                        "--set", "taylor_green.allow_high_mach=false"],
     ["taylor_green.Ma", "allow_high_mach"], {}),
    ("unknown-scheme", None, ["--set", "scheme=foo"], ["unknown scheme 'foo'", "delta_sph"], {}),
    ("unknown-backend", None, ["--set", "numerics.backend=opencl"],
     ["numerics.backend", "['cpu', 'cuda']", "'opencl'"], {}),
    ("packed-with-perturb", None, ["--set", "taylor_green.start=packed",
                                   "--set", "taylor_green.perturb=0.2"],
     ["taylor_green.perturb", "lattice start only"], {}),
    ("unknown-case-set", None, ["--set", "case=foo"], ["unknown case 'foo'", "taylor_green"],
     {}),
    ("unknown-case-name", "nosuchcase", [], ["unknown case 'nosuchcase'", "taylor_green"], {}),
    ("invalid-toml", "bad.toml", [], ["bad.toml", "not valid TOML"], {"bad.toml": BAD_TOML}),
    ("missing-toml", "missing.toml", [], ["missing.toml", "not found"], {}),
    ("toml-unknown-key", "case.toml", [], ["unknown key taylor_green.Rey"],
     {"case.toml": "[taylor_green]\nRey = 5\n"}),
    ("toml-not-utf8", "latin.toml", [], ["latin.toml"], {"latin.toml": b"# caf\xe9\n"}),
    ("set-without-equals", None, ["--set", "taylor_green.Re"],
     ["taylor_green.Re", "key=value"], {}),
    ("set-empty-key", None, ["--set", "=3"], ["empty key"], {}),
    ("outputs-exceed-the-disk", None, ["--set", "output.snapshot_every=1e-12"],
     ["would take about", "snapshots of", "free", "output.snapshot_every"], {}),
    ("unknown-snapshot-field", None, ["--set", "output.snapshot_fields=velocity,vorticity"],
     ["output.snapshot_fields", "unknown field 'vorticity'", "velocity, rho"], {}),
    ("threads-above-the-machine", None, ["--set", "numerics.threads=100000"],
     ["numerics.threads = 100000", "this machine runs at most"], {}),
    ("unknown-option", None, ["--bogus"], ["unrecognized arguments", "--bogus"], {}),
    ("restart-missing-dir", None, [], ["nodir", "does not exist"], {}),
    ("restart-no-params", None, [], ["emptyrun", "no params.toml"], {"emptyrun/notes.txt": "x"}),
    ("restart-with-out", None, [], ["--restart takes no CASE, --out or --init-from"], {}),
    ("restart-with-init-from", None, [], ["--restart takes no CASE, --out or --init-from"], {}),
    ("init-from-not-a-run", None, ["--init-from", "notrun"],
     ["--init-from", "notrun", "not a lesph run directory"], {"notrun/notes.txt": "x"}),
]
RESTART_ARGS = {
    "restart-missing-dir": ["--restart", "nodir", "--quiet"],
    "restart-no-params": ["--restart", "emptyrun", "--quiet"],
    "restart-with-out": ["--restart", "somerun", "--out", "OUT", "--quiet"],
    "restart-with-init-from": ["--restart", "somerun", "--init-from", "other", "--quiet"],
}


# one Python process runs every bad input through lesph's entry point in turn (in its own
# directory, stdout and stderr captured per call): the imports are paid once, not 50 times
BAD_INPUT_DRIVER = """
import contextlib, io, json, os, sys, traceback
from lesph.cli import main
out = {}
for name, d, args in json.loads(sys.stdin.read()):
    os.chdir(d)
    o, e = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(o), contextlib.redirect_stderr(e):
        try:
            code = main(args)
        except SystemExit as x:
            code = x.code if isinstance(x.code, int) else 1
        except BaseException:
            traceback.print_exc()
            code = 1
    out[name] = (code, o.getvalue(), e.getvalue())
sys.stdout.write(json.dumps(out))
"""


@pytest.fixture(scope="module")
def bad_input_runs(tmp_path_factory):
    """All BAD_INPUTS, each in its own directory, through ``lesph.cli.main`` in one child
    process: id -> (directory, tree before, completed process)."""
    jobs = {}
    for name, case, bad, _, files in BAD_INPUTS:
        d = tmp_path_factory.mktemp(name)
        for rel, content in files.items():
            p = d / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(content if isinstance(content, bytes) else content.encode())
        if name in RESTART_ARGS:
            args = ["run", *RESTART_ARGS[name]]
        else:
            args = ["run", *([case] if case else []), *TINY, *bad, "--out", "OUT"]
        jobs[name] = (d, tree(d), args)
    r = subprocess.run([sys.executable, "-c", BAD_INPUT_DRIVER], capture_output=True, text=True,
                       timeout=TIMEOUT, input=json.dumps(
                           [(n, str(d), [str(a) for a in args])
                            for n, (d, _, args) in jobs.items()]))
    assert r.returncode == 0, describe(r)
    done = json.loads(r.stdout)
    return {n: (d, before, subprocess.CompletedProcess(args, *done[n]))
            for n, (d, before, args) in jobs.items()}


@pytest.mark.parametrize("name, expect", [(c[0], c[3]) for c in BAD_INPUTS],
                         ids=[c[0] for c in BAD_INPUTS])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(bad_input_runs, name, expect):
    d, before, r = bad_input_runs[name]
    error_line(r, has=tuple(expect))
    assert tree(d) == before  # no OUT, no runs/, inputs untouched


# The registry holds one case and one scheme, so a section of "another" case or scheme is
# provoked by registering aliases before the command line runs.
REGISTRY_DRIVER = """
import sys
from lesph.cases import CASES
from lesph.schemes import SCHEMES
CASES["other_case"] = CASES["taylor_green"]
SCHEMES["other_scheme"] = SCHEMES["delta_sph"]
from lesph.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("override", ["other_scheme.delta=0.1", "other_case.Re=10"])
def test_section_of_another_case_or_scheme(tmp_path, override):
    section = override.split(".")[0]
    r = run_cli(["run", *TINY, "--set", override, "--out", "OUT"], tmp_path,
                code=REGISTRY_DRIVER)
    error_line(r, has=(f"section [{section}] given", "'taylor_green'", "'delta_sph'"))
    assert not (tmp_path / "OUT").exists()


def test_high_mach_allowed_runs_with_warning(tmp_path):
    r = run_cli(["run", *TINY, "--set", "taylor_green.Ma=0.2",
                 "--set", "taylor_green.allow_high_mach=true", "--out", "OUT"], tmp_path)
    assert r.returncode == 0, describe(r)
    assert "Traceback" not in r.stderr
    warn = [ln for ln in r.stderr.splitlines() if "warning" in ln and "Ma" in ln]
    assert warn and warn[0].startswith("lesph: warning:"), describe(r)
    assert "lesph: error" not in r.stderr
    params = tomllib.loads((tmp_path / "OUT" / "params.toml").read_text())
    assert params["taylor_green"]["Ma"] == 0.2 and params["taylor_green"]["allow_high_mach"]


# --------------------------------------------------------------------------
# output directory problems
# --------------------------------------------------------------------------


def test_out_under_a_regular_file_is_refused(tmp_path):
    (tmp_path / "somefile").write_bytes(b"not a directory\n")
    before = tree(tmp_path)
    r = run_cli(["run", *TINY, "--out", "somefile/run"], tmp_path)
    error_line(r, has=("somefile/run", "not writable"))
    assert tree(tmp_path) == before


def test_out_is_a_regular_file_is_refused(tmp_path):
    (tmp_path / "OUT").write_bytes(b"precious\n")
    before = tree(tmp_path)
    r = run_cli(["run", *TINY, "--out", "OUT"], tmp_path)
    error_line(r, has=("OUT", "already exists"))
    assert tree(tmp_path) == before


def test_non_empty_out_is_refused_and_left_untouched(tmp_path):
    out = tmp_path / "OUT"
    (out / "particles").mkdir(parents=True)
    (out / "notes.txt").write_bytes(b"my notes\n")
    (out / "params.toml").write_bytes(b"# someone else's run\n")
    (out / "particles" / "snap_00000.vtp").write_bytes(os.urandom(256))
    before = tree(tmp_path)
    r = run_cli(["run", *TINY, "--out", "OUT"], tmp_path)
    error_line(r, has=("OUT", "already exists", "--restart"))
    assert tree(tmp_path) == before


# --------------------------------------------------------------------------
# restart problems
# --------------------------------------------------------------------------


def test_restart_with_all_checkpoints_corrupt(run_copy):
    cks = sorted((run_copy / "checkpoints").glob("ckpt_*.h5"))
    assert len(cks) == 2
    cks[0].write_bytes(os.urandom(4096))                      # not HDF5 at all
    cks[1].write_bytes(cks[1].read_bytes()[:1000])            # HDF5 signature, truncated
    before = tree(run_copy.parent)
    r = run_cli(["run", "--restart", "RUN", "--quiet"], run_copy.parent)
    error_line(r, alone=False, has=("cannot restart", "no readable checkpoint", "RUN"))
    assert tree(run_copy.parent) == before


def test_restart_skips_a_corrupt_newest_checkpoint(run_copy):
    cks = sorted((run_copy / "checkpoints").glob("ckpt_*.h5"))
    assert len(cks) == 2
    cks[-1].write_bytes(b"garbage" * 100)
    r = run_cli(["run", "--restart", "RUN", "--quiet"], run_copy.parent)
    assert r.returncode == 0, describe(r)
    warn = [ln for ln in r.stderr.splitlines() if cks[-1].name in ln]
    assert warn and warn[0].startswith("lesph: warning:"), describe(r)
    # continued from step 1 to t_end: step 2 redone, series without duplicates
    header, rows = read_series(run_copy / "timeseries.csv")
    assert [int(row[header.index("step")]) for row in rows] == [0, 1, 2]
    assert float(rows[-1][header.index("t")]) == 0.01
    lio.read_checkpoint(cks[-1])  # rewritten whole
    # the unreadable file was kept aside, byte for byte, not deleted
    aside = cks[-1].with_name(cks[-1].name + ".corrupt")
    assert aside.read_bytes() == b"garbage" * 100
    aside.unlink()
    check_whole(run_copy)


@pytest.mark.parametrize("override, key", [
    ("taylor_green.Re=5", "taylor_green.Re"),
    ("time.dt=0.001", "time.dt"),
    ("scheme=foo", "scheme"),
    ("numerics.energy_budget=false", "numerics.energy_budget"),
])
def test_restart_rejects_non_overridable_key(run_copy, override, key):
    before = tree(run_copy.parent)
    r = run_cli(["run", "--restart", "RUN", "--set", override, "--quiet"], run_copy.parent)
    error_line(r, has=(key, "cannot be changed on restart"))
    assert tree(run_copy.parent) == before


@pytest.mark.parametrize("override, expect", [
    ("output.bogus=1", ("unknown key output.bogus",)),
    ("time.t_end=abc", ("time.t_end", "expected a number")),
    ("time.t_end", ("time.t_end", "key=value")),
])
def test_restart_rejects_bad_override(run_copy, override, expect):
    before = tree(run_copy.parent)
    r = run_cli(["run", "--restart", "RUN", "--set", override, "--quiet"], run_copy.parent)
    error_line(r, has=expect)
    assert tree(run_copy.parent) == before


@pytest.mark.parametrize("victim, junk", [("particles.pvd", "garbage\n"),
                                          ("timeseries.csv", "t,step\n1\n")])
def test_restart_with_corrupt_index_files_is_one_line(run_copy, victim, junk):
    (run_copy / victim).write_text(junk)
    r = run_cli(["run", "--restart", "RUN", "--quiet"], run_copy.parent)
    error_line(r, alone=False, has=(victim,))


# --------------------------------------------------------------------------
# 2. a good run
# --------------------------------------------------------------------------


def test_good_run_leaves_a_complete_run_directory(base_run):
    run, r = base_run
    assert "Traceback" not in r.stderr and "lesph: error" not in r.stderr
    assert "lesph: done:" in r.stderr
    params = tomllib.loads((run / "params.toml").read_text())
    assert params["case"] == "taylor_green" and params["scheme"] == "delta_sph"
    assert params["taylor_green"]["L_dx"] == 20 and params["time"]["t_end"] == 0.01
    assert {"time", "output", "numerics", "delta_sph"} <= set(params)

    versions = json.loads((run / "versions.json").read_text())
    assert {"lesph", "numpy", "numba"} <= set(versions)
    assert all(isinstance(versions[k], str) and versions[k] for k in ("lesph", "numpy", "numba"))

    header, rows = read_series(run / "timeseries.csv")
    for col in ["t", "step", "dt", "dt_limit", "E_K", "E_C", "P_x", "P_y", "u_max",
                "rho_min", "rho_max"]:
        assert col in header, header
    col = {c: i for i, c in enumerate(header)}
    steps = [int(row[col["step"]]) for row in rows]
    assert steps == list(range(len(steps))) and len(steps) >= 2
    assert float(rows[0][col["t"]]) == 0.0 and float(rows[-1][col["t"]]) == 0.01
    assert all(0.9 < float(row[col["rho_min"]]) <= float(row[col["rho_max"]]) < 1.1
               for row in rows)

    entries = lio.PVDIndex(run / "particles.pvd").entries
    assert len(entries) >= 2 and entries[0][0] == 0.0 and entries[-1][0] == 0.01
    for _, rel in entries:
        pts, data = lio.read_vtp(run / rel)
        assert pts.shape == (3, 400)
        assert {"velocity", "rho", "m", "id"} <= set(data)

    cks = sorted((run / "checkpoints").glob("*.h5"))
    assert cks
    arrays, attrs = lio.read_checkpoint(cks[-1])
    assert arrays["x"].shape == (2, 400)
    assert attrs["t"] == 0.01 and attrs["step"] == steps[-1]
    assert attrs["params"] == params
    counts = check_whole(run)
    assert not [p for p in run.rglob("*") if ".tmp-" in p.name]
    assert counts[".h5"] == len(cks)


def test_params_toml_reproduces_the_resolved_parameters(base_run, tmp_path):
    run, _ = base_run
    r = run_cli(["run", run / "params.toml", "--out", "RUN2", "--quiet"], tmp_path)
    assert r.returncode == 0, describe(r)
    first = (run / "params.toml").read_text()
    again = (tmp_path / "RUN2" / "params.toml").read_text()
    assert tomllib.loads(again) == tomllib.loads(first)
    assert again == first
    # and the same trajectory: the runs are deterministic
    _, rows1 = read_series(run / "timeseries.csv")
    _, rows2 = read_series(tmp_path / "RUN2" / "timeseries.csv")
    assert [r[:8] for r in rows1] == [r[:8] for r in rows2]


# --------------------------------------------------------------------------
# 3. blow-up
# --------------------------------------------------------------------------

# dt = 0.05 is ~4x the acoustic limit h/(c0 + U) = 0.125/11 at L/dx = 16: the density leaves
# the +-20 % band within a few steps (at step 3 at the time of writing).
BLOWUP = ["--set", "taylor_green.L_dx=16", "--set", "time.dt=0.05", "--set", "time.t_end=1",
          "--set", "output.checkpoint_every_steps=1", "--quiet"]


def test_blow_up_exits_3_and_keeps_the_last_good_checkpoint(tmp_path):
    r = run_cli(["run", *BLOWUP, "--out", "RUN"], tmp_path)
    line = error_line(r, EXIT_BLOWUP, alone=False, has=("blow-up", "t = ", "step", "particle"))
    m = re.search(r"blow-up at t = ([0-9.eE+-]+), step (\d+): particle id (\d+) at "
                  r"x = \[([^\]]*)\]: density rho = ([0-9.eE+-]+)", line)
    assert m, line
    t_bad, step_bad = float(m.group(1)), int(m.group(2))
    assert step_bad >= 2
    assert t_bad == pytest.approx(0.05 * step_bad)
    run = tmp_path / "RUN"
    steps = ckpt_steps(run)
    assert steps and steps[-1] == step_bad - 1  # the last good step
    arrays, attrs = lio.read_checkpoint(run / "checkpoints" / f"ckpt_{steps[-1]:08d}.h5")
    assert attrs["step"] == step_bad - 1
    assert attrs["t"] == pytest.approx(0.05 * (step_bad - 1))
    pts, data = lio.read_vtp(run / "blowup.vtp")
    assert pts.shape == (3, 256) and "rho" in data
    # the message's id names the particle by its `id` field: at the position and with the
    # density the message gives (printed to 4 and 6 digits)
    i = np.flatnonzero(data["id"] == int(m.group(3)))
    assert i.size == 1
    x_msg = np.array(m.group(4).split(), dtype=float)
    assert np.allclose(pts[:2, i[0]], x_msg, rtol=1e-3, atol=1e-4)
    assert data["rho"][i[0]] == pytest.approx(float(m.group(5)), rel=1e-5)
    check_whole(run)


# --------------------------------------------------------------------------
# 4. killed in the middle of writing an output file
# --------------------------------------------------------------------------

# Wrap lesph.io.atomic_write (which every writer uses): on the N-th write of a file whose name
# ends with SUFFIX the writer fills the temporary file, then the process dies half way through,
# before the rename: the temporary file holds half the bytes, os._exit skips every cleanup.
KILL_DRIVER = """
import contextlib, os, sys
import lesph.io.atomic as lio
suffix, nth = sys.argv[1], int(sys.argv[2])
orig = lio.atomic_write
calls = 0

@contextlib.contextmanager
def atomic_write(path):
    global calls
    if os.fspath(path).endswith(suffix):
        calls += 1
        if calls == nth:
            with orig(path) as f:
                yield f
                if not f.closed:
                    f.flush()
                os.truncate(f.name, os.path.getsize(f.name) // 2)
                os._exit(86)
    with orig(path) as f:
        yield f

lio.atomic_write = atomic_write
from lesph.cli import main
sys.exit(main(sys.argv[3:]))
"""


def run_killed(tmp_path, suffix, nth, args):
    r = run_cli([suffix, nth, "run", *args, "--out", "RUN", "--quiet"], tmp_path,
                code=KILL_DRIVER)
    assert r.returncode == EXIT_KILLED, describe(r)
    return tmp_path / "RUN"


def stale_temps(run: Path) -> list[Path]:
    return [p for p in run.rglob("*") if ".tmp-" in p.name]


def test_killed_while_writing_second_snapshot(tmp_path):
    # dt ~ 0.0091: no snapshot after step 1 (t < 0.015), checkpoint 1; snapshot 2 after step 2
    args = ["--set", "scheme=delta_sph", "--set", "taylor_green.start=lattice",
            "--set", "taylor_green.L_dx=20", "--set", "time.t_end=0.03",
            "--set", "output.snapshot_every=0.015", "--set", "output.checkpoint_every_steps=1"]
    run = run_killed(tmp_path, ".vtp", 2, args)
    temps = stale_temps(run)
    assert [p.name.split(".tmp-")[0] for p in temps] == [".snap_00001.vtp"]
    assert temps[0].stat().st_size > 0
    assert not (run / "particles" / "snap_00001.vtp").exists()
    lio.read_vtp(run / "particles" / "snap_00000.vtp")
    assert [rel for _, rel in lio.PVDIndex(run / "particles.pvd").entries] == \
        ["particles/snap_00000.vtp"]
    assert ckpt_steps(run) == [1]
    counts = check_whole(run)
    assert counts[".vtp"] == 1 and counts[".h5"] == 1

    # the restart resumes from checkpoint 1 and rewrites snapshot 1 under its final name
    r = run_cli(["run", "--restart", "RUN", "--quiet"], tmp_path)
    assert r.returncode == 0, describe(r)
    entries = lio.PVDIndex(run / "particles.pvd").entries
    assert entries[0] == (0.0, "particles/snap_00000.vtp")
    assert entries[1][1] == "particles/snap_00001.vtp" and entries[-1][0] == 0.03
    assert len({rel for _, rel in entries}) == len(entries)
    check_whole(run)


def test_killed_while_writing_second_checkpoint_then_restart(tmp_path):
    args = ["--set", "scheme=delta_sph", "--set", "taylor_green.start=lattice",
            "--set", "taylor_green.L_dx=20", "--set", "time.t_end=0.03",
            "--set", "output.checkpoint_every_steps=1"]
    run = run_killed(tmp_path, ".h5", 2, args)
    temps = stale_temps(run)
    assert [p.name.split(".tmp-")[0] for p in temps] == [".ckpt_00000002.h5"]
    assert temps[0].stat().st_size > 0
    assert ckpt_steps(run) == [1]
    _, attrs = lio.read_checkpoint(run / "checkpoints" / "ckpt_00000001.h5")
    assert attrs["step"] == 1
    lio.read_vtp(run / "particles" / "snap_00000.vtp")
    assert lio.PVDIndex(run / "particles.pvd").entries[0][1] == "particles/snap_00000.vtp"
    check_whole(run)

    r = run_cli(["run", "--restart", "RUN", "--quiet"], tmp_path)
    assert r.returncode == 0, describe(r)
    assert "Traceback" not in r.stderr
    header, rows = read_series(run / "timeseries.csv")
    steps = [int(row[header.index("step")]) for row in rows]
    assert steps == list(range(len(steps)))  # no duplicated rows from the abandoned step 2
    assert float(rows[-1][header.index("t")]) == 0.03
    _, attrs = lio.read_checkpoint(run / "checkpoints" / f"ckpt_{ckpt_steps(run)[-1]:08d}.h5")
    assert attrs["t"] == 0.03 and attrs["step"] == steps[-1]
    check_whole(run)


def test_cases_lists_every_case_and_scheme_as_toml(tmp_path):
    """`lesph cases` prints every case's, scheme's and section's parameters with their defaults
    as a valid TOML document (comment lines name the defaults a case sets, e.g. its scheme)."""
    from lesph.cases import CASES
    from lesph.schemes import SCHEMES
    r = run_cli(["cases"], tmp_path)
    assert r.returncode == 0, describe(r)
    doc = tomllib.loads(r.stdout)
    for name, c in {**CASES, **SCHEMES}.items():
        assert doc[name] == {k: p.default for k, p in c.PARAMS.items()}, name
    assert '#   sets scheme = "ql_delta_les" unless given' in r.stdout


def test_cuda_backend_without_a_gpu_is_one_line_exit_2(tmp_path):
    """numerics.backend = cuda (and lesph bench --backend cuda) where no GPU can run: one line,
    exit 2, nothing written (CI machines have no GPU; on one that has, there is nothing to
    refuse)."""
    probe = run_cli([], tmp_path, "from lesph.backends import cuda; print(cuda.device_status())")
    if probe.stdout.startswith("(True"):
        pytest.skip(f"a GPU can run here: {probe.stdout.strip()}")
    r = run_cli(["run", *TINY, "--set", "numerics.backend=cuda", "--out", "OUT"], tmp_path)
    error_line(r, has=("numerics.backend = 'cuda' cannot run here",))
    assert not (tmp_path / "OUT").exists() and not (tmp_path / "runs").exists()
    r = run_cli(["bench", "--backend", "cuda", "--sizes", "24"], tmp_path)
    error_line(r, has=("--backend cuda cannot run here",))
    assert not (tmp_path / "bench.json").exists()


def test_one_case_its_run_help_and_the_version(tmp_path):
    """`lesph cases dam_break` shows that case alone (its description and its settings as
    TOML), `lesph cases sps` a scheme's, `lesph run dam_break --help` the options and then the
    case's settings; an unknown name is one line, exit 2; `lesph --version` names the version
    (and the commit of a git checkout)."""
    from lesph import __version__
    from lesph.cases import CASES
    from lesph.schemes import SCHEMES
    r = run_cli(["cases", "dam_break"], tmp_path)
    assert r.returncode == 0, describe(r)
    doc = tomllib.loads(r.stdout)
    assert doc == {"dam_break": {k: p.default for k, p in CASES["dam_break"].PARAMS.items()}}
    assert "Martin & Moyce" in r.stdout and "[taylor_green]" not in r.stdout
    r = run_cli(["cases", "sps"], tmp_path)
    assert tomllib.loads(r.stdout) == {"sps": {k: p.default for k, p in
                                               SCHEMES["sps"].PARAMS.items()}}
    r = run_cli(["run", "dam_break", "--help"], tmp_path)
    assert r.returncode == 0, describe(r)
    assert "--restart RUN_DIR" in r.stdout and "[dam_break]" in r.stdout
    assert "H_dx = 40" in r.stdout and not (tmp_path / "runs").exists()
    error_line(run_cli(["cases", "nope"], tmp_path), has=("unknown name 'nope'", "dam_break"))
    r = run_cli(["--version"], tmp_path)
    assert r.returncode == 0 and r.stdout.startswith(f"lesph {__version__}"), describe(r)


def test_the_banner_names_the_threads_that_run(tmp_path):
    """numerics.threads = 0 runs on every core Numba may use; the banner says how many."""
    import numba
    r = run_cli(["run", *TINY, "--set", "numerics.threads=0", "--out", "OUT"], tmp_path)
    assert r.returncode == 0, describe(r)
    n = numba.config.NUMBA_NUM_THREADS
    banner = [ln for ln in r.stderr.splitlines() if "-> OUT" in ln]
    assert banner == [f"lesph: taylor_green with delta_sph on {n} thread{'s' if n > 1 else ''}"
                      f" -> OUT"], describe(r)
