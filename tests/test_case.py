"""The public case API: a case file run, restarted and continued without its original file,
bitwise; its errors as one line naming the file and line; cases of installed packages."""

from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap
import tomllib
from pathlib import Path

import numpy as np
import pytest

from lesph import io as lio
from lesph.case import Case, Param, lattice
from lesph.config import ConfigError

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "shear_wave.py"
TINY = ["--set", "shear_wave.L_dx=24", "--set", "time.t_end=0.1", "--set", "numerics.threads=1",
        "--set", "output.snapshot_every=0.05", "--set", "output.checkpoint_every=0.05",
        "--quiet"]


def cli(args, cwd, env=None):
    return subprocess.run([sys.executable, "-m", "lesph", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300, env=env)


def one_error(r, *has):
    assert r.returncode == 2, r.stderr
    errors = [ln for ln in r.stderr.splitlines() if ln.startswith("lesph: error:")]
    assert len(errors) == 1 and "Traceback" not in r.stderr, r.stderr
    for h in has:
        assert h in errors[0], (h, errors[0])
    return errors[0]


def test_lattice_fills_the_box_cell_centred():
    x = lattice((0.0, 0.0), (1.0, 0.5), 1 / 64)
    assert x.shape == (2, 64 * 32)
    assert x[0].min() == pytest.approx(1 / 128) and x[1].max() == pytest.approx(0.5 - 1 / 128)
    with pytest.raises(ConfigError, match="dx must be > 0"):
        lattice((0, 0), (1, 1), 0.0)


def test_a_case_checks_what_it_is_given():
    def f(*a):
        return None
    with pytest.raises(ConfigError, match="must be an identifier"):
        Case("my flow", f, f)
    with pytest.raises(ConfigError, match="parameter 'n' must be a Param"):
        Case("c", f, f, params={"n": 3})
    c = Case("c", f, f, params={"n": Param(int, 3, "count")})
    with pytest.raises(ConfigError, match="setup\\(\\) must return a Setup"):
        c.setup({})


def test_case_file_run_restart_without_the_file_is_bitwise(tmp_path):
    """A run of a case file keeps a copy (RUN/case/, its SHA-256 in case.toml); stopped half-way
    and restarted after the original file is gone, it ends bitwise as a run never stopped."""
    mine = tmp_path / "my" / "shear_wave.py"
    mine.parent.mkdir()
    shutil.copy(EXAMPLE, mine)
    r = cli(["run", mine, *TINY, "--out", "A"], tmp_path)
    assert r.returncode == 0, r.stderr
    rec = tomllib.loads((tmp_path / "A" / "case" / "case.toml").read_text())
    assert rec["name"] == "shear_wave" and (tmp_path / "A" / "case" / "shear_wave.py").is_file()
    r = cli(["run", mine, *TINY, "--set", "time.max_steps=6", "--out", "B"], tmp_path)
    assert r.returncode == 0, r.stderr
    shutil.rmtree(mine.parent)
    r = cli(["run", "--restart", "B", "--set", "time.max_steps=0", "--quiet"], tmp_path)
    assert r.returncode == 0, r.stderr
    sa, sb = (lio.read_csv(tmp_path / d / "timeseries.csv") for d in ("A", "B"))
    assert sa[0] == sb[0]
    keep = [k for k, c in enumerate(sa[0]) if c != "wall_s"]       # the clock is not physics
    assert [[r[k] for k in keep] for r in sa[1]] == [[r[k] for k in keep] for r in sb[1]]
    a = lio.read_checkpoint(sorted((tmp_path / "A" / "checkpoints").glob("*.h5"))[-1])[0]
    b = lio.read_checkpoint(sorted((tmp_path / "B" / "checkpoints").glob("*.h5"))[-1])[0]
    for f in ("x", "u", "rho"):
        assert np.array_equal(a[f], b[f]), f
    # a copy that does not match its record is refused
    copy = tmp_path / "B" / "case" / "shear_wave.py"
    copy.write_text(copy.read_text() + "\n# edited\n")
    one_error(cli(["run", "--restart", "B", "--set", "time.t_end=0.2", "--quiet"], tmp_path),
              "does not match the SHA-256")


def test_init_from_a_case_file_run(tmp_path):
    """--init-from a case-file run: the new run (its own copy of the file) starts from the
    source's u and rho at the source's time."""
    r = cli(["run", EXAMPLE, *TINY, "--out", "S"], tmp_path)
    assert r.returncode == 0, r.stderr
    r = cli(["run", EXAMPLE, *TINY, "--set", "shear_wave.L_dx=32", "--set", "time.t_end=0.15",
             "--init-from", "S", "--out", "F"], tmp_path)
    assert r.returncode == 0, r.stderr
    t0 = float((tmp_path / "F" / "timeseries.csv").read_text().splitlines()[1].split(",")[0])
    assert t0 == pytest.approx(0.1)


BAD_FILES = [
    ("raises.py", "import math\nx = 1\ny = math.sqrt(-1)\n", ["raises.py:3", "ValueError",
                                                              "math domain error"]),
    ("syntax.py", "def f(:\n    pass\n", ["syntax.py:1", "SyntaxError"]),
    ("nocase.py", "x = 3\n", ["must define exactly one lesph.case.Case, found 0"]),
    ("builtin.py", "from lesph.case import Case\nf = lambda *a: None\n"
                   "case = Case('dam_break', f, f)\n", ["'dam_break'", "built-in"]),
    ("badparticles.py", textwrap.dedent("""\
        from lesph.case import Case, Setup, Box, smoothing_length
        def setup(p):
            return Setup(dim=2, box=Box((0, 0), (1, 1), (True, True)), dx=1 / 32,
                         h=smoothing_length(1 / 32), rho0=1.0, c0=10.0, nu=0.01, U=1.0)
        def particles(p, s):
            return {"x": None}["y"]
        case = Case("bad", setup, particles)
        """), ["badparticles.py:6", "particles()", "KeyError"]),
    ("smallbox.py", textwrap.dedent("""\
        import numpy as np
        from lesph.case import Case, Setup, Box, Particles, lattice, smoothing_length
        def setup(p):
            return Setup(dim=2, box=Box((0, 0), (1, 1), (True, True)), dx=1 / 8,
                         h=smoothing_length(1 / 8), rho0=1.0, c0=10.0, nu=0.01, U=1.0)
        def particles(p, s):
            x = lattice((0, 0), (1, 1), 1 / 8)
            n = x.shape[1]
            return Particles(x, 0 * x, np.ones(n), np.ones(n), np.arange(n))
        case = Case("small", setup, particles)
        """), ["case small", "shorter than 3 cutoffs"]),
    # the moving wall of examples/stokes_second.py with a velocity that is not finite, and
    # with a motion for a body its particles do not have
    ("nanmotion.py", (ROOT / "examples" / "stokes_second.py").read_text().replace(
        "U * math.cos(omega * t), 0.0", "U * math.cos(omega * t) * math.inf * 0.0, 0.0"),
     [r"Motion: velocity(0) is not finite"]),
    ("nobody.py", (ROOT / "examples" / "stokes_second.py").read_text().replace(
        "return {1: Motion(", "return {2: Motion("),
     ["the wall bodies of its particles ([1]) are not those motion() moves ([2])"]),
    # examples/taylor_couette.py with its velocity line reaching outside the box, and with a
    # turning body whose motion has no pivot
    ("farprobe.py", (ROOT / "examples" / "taylor_couette.py").read_text().replace(
        '(p["R2"] - dr, 0.0), LINE)', '(p["R2"] + 10.0, 0.0), LINE)'),
     ["probe 'line1_ux': the point (2.4625, 0) is outside the domain (-2.25, -2.25) .. "
      "(2.25, 2.25)"]),
    ("nopivot.py", (ROOT / "examples" / "taylor_couette.py").read_text().replace(
        ", centre=(0.0, 0.0))}", ")}"),
     ["nopivot.py:", "motion(): Motion: a rotation needs its centre"]),
]


@pytest.mark.parametrize("name, text, has", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_a_bad_case_file_is_one_line_naming_file_and_line(tmp_path, name, text, has):
    (tmp_path / name).write_text(text)
    one_error(cli(["run", name, "--out", "OUT", "--quiet"], tmp_path), *has)
    assert not (tmp_path / "OUT").exists()


def test_cases_shows_a_case_file_as_toml(tmp_path):
    r = cli(["cases", EXAMPLE], tmp_path)
    assert r.returncode == 0, r.stderr
    from lesph.cases import load_file
    case = load_file(EXAMPLE, register_it=False)
    assert tomllib.loads(r.stdout) == {"shear_wave": {k: p.default
                                                      for k, p in case.PARAMS.items()}}
    assert "sets scheme = \"delta_sph\"" in r.stdout


def test_a_package_registers_a_case_through_its_entry_point(tmp_path):
    """An installed distribution (here a dist-info folder on the path, as pip leaves one)
    whose entry point in group lesph.cases names a Case: `lesph run NAME` finds it."""
    pkg = tmp_path / "site" / "myflows"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text(EXAMPLE.read_text().replace('"shear_wave"', '"pkg_wave"'))
    info = tmp_path / "site" / "myflows-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: myflows\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[lesph.cases]\npkg_wave = myflows:case\n")
    import os
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "site")}
    r = cli(["run", "pkg_wave", "--set", "pkg_wave.L_dx=24", "--set", "time.t_end=0.02",
             "--set", "numerics.threads=1", "--quiet", "--out", "P"], tmp_path, env=env)
    assert r.returncode == 0, r.stderr
    assert "max|u| against the exact decay" in r.stderr
    assert 'case = "pkg_wave"' in (tmp_path / "P" / "params.toml").read_text()
    r = cli(["cases"], tmp_path, env=env)
    assert "# case pkg_wave:" in r.stdout
