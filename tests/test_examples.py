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


def test_the_cylinder_array_reaches_the_balance_of_drag_and_body_force(tmp_path):
    """examples/cylinder_array.py at 16 particles per cell: the steady force on the cylinder
    (its force probe) balances the body force on the fluid, sum_f m_f g, within 0.5 % (the
    momentum balance a wrong force would break; at tU/L 0.3 the flow is steady to 1e-3), its
    pressure part is between a quarter and three quarters of it, and the closing line gives
    K within 10 % of Sangani & Acrivos' (validation/cylinder_array has the convergence)."""
    r = lesph(["run", EXAMPLES / "cylinder_array.py", "--set", "cylinder_array.L_dx=16",
               "--set", "numerics.threads=1", "--set", "output.snapshot_every=0", "--quiet",
               "--out", "cyl"], tmp_path)
    cols, rows = lio.read_csv(tmp_path / "cyl" / "timeseries.csv")
    F, Fp = (np.array([row[cols.index(c)] for row in rows]) for c in ("cyl_Fx", "cyl_Fpx"))
    arrays = lio.read_checkpoint(sorted((tmp_path / "cyl" / "checkpoints").glob("*.h5"))[-1])[0]
    body = arrays["m"][arrays["kind"] == 0].sum() * 1.0        # g = 1 m/s^2
    assert abs(F[-1] / body - 1.0) < 5e-3
    assert abs(F[-1] / F[-2] - 1.0) < 1e-3
    assert 0.25 < Fp[-1] / F[-1] < 0.75
    k = float(r.stderr.split("drag K = F/(mu U) = ")[1].split()[0])
    assert abs(k / 51.53 - 1.0) < 0.10


def test_a_cylinder_array_run_restarts_bitwise(tmp_path):
    """Stopped after 6 steps and restarted, the cylinder array (its wall normals from the
    checkpoint) ends 14 steps bitwise as a run never stopped, force probes included."""
    common = ["--set", "cylinder_array.L_dx=16", "--set", "numerics.threads=1", "--set",
              "output.snapshot_every=0", "--quiet"]
    lesph(["run", EXAMPLES / "cylinder_array.py", *common, "--set", "time.max_steps=14",
           "--out", "A"], tmp_path)
    lesph(["run", EXAMPLES / "cylinder_array.py", *common, "--set", "time.max_steps=6",
           "--out", "B"], tmp_path)
    lesph(["run", "--restart", "B", "--set", "time.max_steps=14", "--quiet"], tmp_path)
    (ca, ra), (cb, rb) = (lio.read_csv(tmp_path / d / "timeseries.csv") for d in ("A", "B"))
    keep = [k for k, c in enumerate(ca) if c != "wall_s"]
    assert ca == cb and "cyl_Fx" in ca
    # B also recorded the step at which it stopped
    step = ca.index("step")
    rb = [r for r in rb if r[step] in {q[step] for q in ra}]
    assert [[r[k] for k in keep] for r in ra] == [[r[k] for k in keep] for r in rb]
    a, b = (lio.read_checkpoint(sorted((tmp_path / d / "checkpoints").glob("*.h5"))[-1])[0]
            for d in ("A", "B"))
    for f in ("x", "u", "rho", "N"):
        assert np.array_equal(a[f], b[f]), f


def test_stokes_second_problem_moves_its_wall_and_follows_the_exact_state(tmp_path):
    """examples/stokes_second.py at H/dx = 12 to t = T/4: the oscillating wall's particles have
    U cos(omega t) and have moved by U sin(omega t) / omega (to 1e-6 U, 1e-6 H: the RK4
    quadrature of the prescribed acceleration and velocity), the resting wall has not moved,
    and the fluid is within 8 % of U of the exact periodic state (4.7 % measured; the
    validation's H/dx = 20 ... 80 converge, validation/stokes_second)."""
    import importlib.util
    import math
    spec = importlib.util.spec_from_file_location("stokes_second", EXAMPLES / "stokes_second.py")
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    lesph(["run", EXAMPLES / "stokes_second.py", "--set", "stokes_second.H_dx=12", "--set",
           "numerics.threads=1", "--set", "time.t_end=0.25", "--set", "output.snapshot_every=0",
           "--quiet", "--out", "s"], tmp_path)
    p = {k: v.default for k, v in ex.case.PARAMS.items()} | {"H_dx": 12}
    end = lio.read_checkpoint(sorted((tmp_path / "s" / "checkpoints").glob("*.h5"))[-1])[0]
    start = ex.particles(p, ex.setup(p))
    order = np.argsort(end["id"])
    x, u, kind, body = (end[f][..., order] for f in ("x", "u", "kind", "body"))
    omega, t = 2 * math.pi, 0.25
    moving, resting = body == 1, (kind == 1) & (body == 0)
    assert moving.sum() > 0 and resting.sum() > 0
    np.testing.assert_allclose(u[0, moving], math.cos(omega * t), atol=1e-6)
    Lx = p["length_dx"] / p["H_dx"]
    shift = np.mod(x[0, moving] - start.x[0, moving] + Lx / 2, Lx) - Lx / 2
    np.testing.assert_allclose(shift, math.sin(omega * t) / omega, atol=1e-6)
    assert np.array_equal(x[:, resting], start.x[:, resting])
    fl = kind == 0
    err = np.abs(u[0, fl] - ex.exact(p, x[1, fl], t)).max()
    assert err < 0.08



def test_taylor_couette_turns_its_inner_cylinder_and_keeps_the_exact_flow(tmp_path):
    """examples/taylor_couette.py at gap/dx = 8 to t = 0.5: the inner cylinder's particles have
    turned by Omega t about the axis (positions to 1e-7 of R1: RK4 of dx/dt = Omega x r) and
    move with Omega x r (to 1e-7), the outer ring has not moved, the fluid is within 10 % of
    Omega R1 of the exact Couette flow (validation/taylor_couette converges from 16 on), and
    the series has the torques and the line probes."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("taylor_couette",
                                                  EXAMPLES / "taylor_couette.py")
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    lesph(["run", EXAMPLES / "taylor_couette.py", "--set", "taylor_couette.gap_dx=8", "--set",
           "numerics.threads=1", "--set", "time.t_end=0.5", "--set", "output.snapshot_every=0",
           "--quiet", "--out", "c"], tmp_path)
    p = {k: v.default for k, v in ex.case.PARAMS.items()} | {"gap_dx": 8}
    s = ex.setup(p)
    end = lio.read_checkpoint(sorted((tmp_path / "c" / "checkpoints").glob("*.h5"))[-1])[0]
    start = ex.particles(p, s)
    order = np.argsort(end["id"])
    x, u, kind, body = (end[f][..., order] for f in ("x", "u", "kind", "body"))
    t = 0.5
    inner, outer = body == 1, (kind == 1) & (body == 0)
    assert inner.sum() > 0 and outer.sum() > 0
    c, sn = np.cos(t), np.sin(t)
    x0 = start.x[:, inner]
    np.testing.assert_allclose(x[:, inner], np.stack([c * x0[0] - sn * x0[1],
                                                      sn * x0[0] + c * x0[1]]), atol=1e-7)
    np.testing.assert_allclose(u[:, inner], np.stack([-x[1, inner], x[0, inner]]), atol=1e-7)
    assert np.array_equal(x[:, outer], start.x[:, outer])
    fl = kind == 0
    assert np.abs(u[:, fl] - ex.exact_velocity(dict(p, nu=s.nu), x[:, fl])).max() < 0.1
    cols, rows = lio.read_csv(tmp_path / "c" / "timeseries.csv")
    assert {"inner_Mz", "inner_Mpz", "outer_Mz", "line0_ux", "line8_uy"} <= set(cols)
    # stopped after 30 steps and restarted: bitwise the run never stopped (the body's angle
    # comes from the clock, its reference time from the checkpoint)
    lesph(["run", EXAMPLES / "taylor_couette.py", "--set", "taylor_couette.gap_dx=8", "--set",
           "numerics.threads=1", "--set", "time.t_end=0.5", "--set", "output.snapshot_every=0",
           "--set", "time.max_steps=30", "--quiet", "--out", "d"], tmp_path)
    lesph(["run", "--restart", "d", "--set", "time.max_steps=0", "--quiet"], tmp_path)
    again = lio.read_checkpoint(sorted((tmp_path / "d" / "checkpoints").glob("*.h5"))[-1])[0]
    for f in ("x", "u", "rho", "N"):
        assert np.array_equal(again[f], lio.read_checkpoint(sorted(
            (tmp_path / "c" / "checkpoints").glob("*.h5"))[-1])[0][f]), f
    # started from that run's end (t = 0.5): the case's particles show the body at t0 = 0.5,
    # so by t = 0.75 it has turned by 0.25 from them
    lesph(["run", EXAMPLES / "taylor_couette.py", "--init-from", "c", "--set",
           "taylor_couette.gap_dx=8", "--set", "numerics.threads=1", "--set", "time.t_end=0.75",
           "--set", "output.snapshot_every=0", "--quiet", "--out", "e"], tmp_path)
    e = lio.read_checkpoint(sorted((tmp_path / "e" / "checkpoints").glob("*.h5"))[-1])[0]
    o = np.argsort(e["id"])
    xe = e["x"][:, o][:, inner]
    c, sn = np.cos(0.25), np.sin(0.25)
    np.testing.assert_allclose(xe, np.stack([c * x0[0] - sn * x0[1], sn * x0[0] + c * x0[1]]),
                               atol=1e-7)
