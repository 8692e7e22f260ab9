"""PySPH against lesph on the same particle count, in one run.

    python benchmarks/pysph_side_by_side.py [--nx 300] [--steps 40] [--json FILE]

PySPH is installed from PyPI into a throw-away virtual environment (``benchmarks/out/pysph-venv``
by default; it is never a dependency of lesph).  Its ``taylor_green`` example runs with WCSPH +
delta-SPH, the Wendland quintic kernel and hdx = 2 (kernel radius 2h = 4 dx, as in lesph), one
thread, no output.  The driver counts and times PySPH's acceleration evaluations (the RHS:
``AccelerationEval.compute``) and the whole ``compute_accelerations`` call (RHS + NNPS update);
the first evaluations (which include compiling) are dropped.

lesph's side is ``lesph.bench`` (the 8 x 8 Taylor-Green array, lattice perturbed by 0.3 dx) for
``delta_sph`` and ``ql_delta_les`` with nx^2 particles, 1 thread.  The flows differ (one vortex
cell against 64), which does not change the cost per particle: both have ~50 neighbours within
the kernel radius.  Reported: microseconds of one core per particle per RHS and the ratio
PySPH / lesph.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import textwrap
import venv
from pathlib import Path

PYSPH = "pysph==1.0b2"
HERE = Path(__file__).resolve().parent

DRIVER = textwrap.dedent('''
    import json, sys, time
    import pysph.sph.acceleration_eval as ae
    import pysph.sph.integrator as integ
    from pysph.examples.taylor_green import TaylorGreen

    rhs, full = [], []
    _compute = ae.AccelerationEval.compute
    _ca = integ.Integrator.compute_accelerations

    def compute(self, t, dt):
        t0 = time.perf_counter()
        _compute(self, t, dt)
        rhs.append(time.perf_counter() - t0)

    def compute_accelerations(self, *a, **k):
        t0 = time.perf_counter()
        _ca(self, *a, **k)
        full.append(time.perf_counter() - t0)

    ae.AccelerationEval.compute = compute
    integ.Integrator.compute_accelerations = compute_accelerations
    nx, steps, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    app = TaylorGreen()
    app.run(["--scheme", "wcsph", "--delta-sph", "--kernel", "WendlandQuintic", "--hdx", "2",
             "--nx", str(nx), "--max-steps", str(steps), "--disable-output", "-d", out,
             "--re", "10000"])
    n = app.particles[0].get_number_of_particles()
    print(json.dumps({"N": n, "rhs_s": rhs, "compute_accelerations_s": full,
                      "integrator": type(app.solver.integrator).__name__}))
''')


def pysph_python(env_dir: Path) -> Path:
    py = env_dir / "bin" / "python"
    if not py.exists():
        print(f"creating {env_dir} and installing {PYSPH} (builds from source, a few minutes)",
              flush=True)
        venv.create(env_dir, with_pip=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", "--upgrade", "pip"], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", PYSPH], check=True)
    return py


def median(v):
    v = sorted(v)
    return 0.5 * (v[(len(v) - 1) // 2] + v[len(v) // 2])


def run_pysph(py: Path, nx: int, steps: int, work: Path) -> dict:
    drv = work / "pysph_driver.py"
    drv.write_text(DRIVER)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    r = subprocess.run([str(py), str(drv), str(nx), str(steps), str(work / "pysph_out")],
                       capture_output=True, text=True, env=env, cwd=work)
    if r.returncode != 0:
        raise SystemExit(f"PySPH run failed:\n{r.stderr[-3000:]}")
    res = json.loads(r.stdout.strip().splitlines()[-1])
    skip = 3                          # compilation and the first NNPS builds
    n = res["N"]
    return {"N": n, "evaluations": len(res["rhs_s"]), "integrator": res["integrator"],
            "us_per_particle_rhs": 1e6 * median(res["rhs_s"][skip:]) / n,
            "us_per_particle_rhs_with_nnps": 1e6 * median(res["compute_accelerations_s"][skip:])
            / n}


def run_lesph(scheme: str, nx: int, repeats: int = 3) -> dict:
    r = subprocess.run([sys.executable, "-m", "lesph.bench", scheme, str(nx), "1", str(repeats),
                        "2"], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"lesph bench failed for {scheme}:\n{r.stderr[-3000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--nx", type=int, default=300, help="particles per side (N = nx^2)")
    ap.add_argument("--steps", type=int, default=40, help="PySPH time steps")
    ap.add_argument("--venv", type=Path, default=HERE / "out" / "pysph-venv")
    ap.add_argument("--json", type=Path, default=HERE / "out" / "pysph_side_by_side.json")
    a = ap.parse_args(argv)
    if a.nx < 16 or a.steps < 8:
        ap.error("--nx must be >= 16 and --steps >= 8")
    a.json.parent.mkdir(parents=True, exist_ok=True)
    py = pysph_python(a.venv)
    load0 = os.getloadavg()[0]
    # interleaved: lesph, PySPH, lesph, so that a change of machine load shows as a spread
    les1 = {s: run_lesph(s, a.nx) for s in ("delta_sph", "ql_delta_les")}
    work = (HERE / "out").resolve()        # PySPH's driver and output, never in results/
    work.mkdir(parents=True, exist_ok=True)
    ps = run_pysph(py, a.nx, a.steps, work)
    les2 = {s: run_lesph(s, a.nx) for s in ("delta_sph", "ql_delta_les")}
    rows = {}
    for s in les1:
        v = sorted([les1[s]["us_per_particle_rhs"], les2[s]["us_per_particle_rhs"]])
        rows[s] = {"us_per_particle_rhs": v, "ratio_pysph_over_lesph":
                   ps["us_per_particle_rhs"] / (0.5 * (v[0] + v[1]))}
    doc = {"benchmark": "pysph_side_by_side", "nx": a.nx, "pysph": PYSPH,
           "pysph_result": ps, "lesph": rows, "loadavg_1min": [load0, os.getloadavg()[0]]}
    a.json.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"N = {ps['N']} (PySPH) / {a.nx ** 2} (lesph), 1 thread; load average "
          f"{load0:.2f} -> {os.getloadavg()[0]:.2f}")
    print(f"PySPH {PYSPH} WCSPH + delta-SPH ({ps['integrator']}): "
          f"{ps['us_per_particle_rhs']:.2f} us/particle/RHS "
          f"({ps['us_per_particle_rhs_with_nnps']:.2f} with the NNPS update), "
          f"{ps['evaluations']} evaluations")
    for s, r in rows.items():
        lo, hi = r["us_per_particle_rhs"]
        print(f"lesph {s:>13}: {lo:.2f}-{hi:.2f} us/particle/RHS;  PySPH / lesph = "
              f"{r['ratio_pysph_over_lesph']:.1f}")
    print(f"wrote {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
