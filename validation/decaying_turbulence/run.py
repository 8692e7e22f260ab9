"""2D decaying turbulence, seed §3: the three LES schemes at Re = 1e4 and 1e6 to tU/L = 5.

    python validation/decaying_turbulence/run.py                 # L/dx = 150, 2 runs at a time
    python validation/decaying_turbulence/run.py --L-dx 300 --jobs 1 --threads 2

Every run is `lesph run decaying_turbulence` with the case's and schemes' defaults (only the scheme,
Re and L/dx are set) in validation/decaying_turbulence/runs/<scheme>_Re<Re>_Ldx<L/dx>.  A finished
run (t = t_end in its time series) is skipped; an interrupted one continues from its checkpoint
with `--restart`.  Figures and tables: plot.py.
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCHEMES = ["ql_delta_les", "delta_les", "sps"]
RES = [1e4, 1e6]


def run_dir(scheme: str, Re: float, L_dx: int) -> Path:
    return HERE / "runs" / f"{scheme}_Re{Re:g}_Ldx{L_dx}"


def finished(d: Path, t_end: float) -> bool:
    f = d / "timeseries.csv"
    if not f.exists():
        return False
    rows = list(csv.DictReader(open(f)))
    return bool(rows) and abs(float(rows[-1]["t"]) - t_end) < 1e-9 * t_end


def run_one(scheme, Re, L_dx, t_end, threads, log):
    d = run_dir(scheme, Re, L_dx)
    if finished(d, t_end):
        return d, 0, 0.0
    base = [sys.executable, "-m", "lesph.cli", "run"]
    if (d / "checkpoints").is_dir() and any((d / "checkpoints").glob("ckpt_*.h5")):
        cmd = base + ["--restart", str(d), "--set", f"numerics.threads={threads}"]
    else:
        cmd = base + ["decaying_turbulence", "--out", str(d)]
        for k, v in {"scheme": scheme, "decaying_turbulence.Re": Re,
                     "decaying_turbulence.L_dx": L_dx, "time.t_end": t_end,
                     "numerics.threads": threads}.items():
            cmd += ["--set", f"{k}={v}"]
    t0 = time.time()
    with open(log, "a") as f:
        f.write(" ".join(cmd) + "\n")
        f.flush()
        rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode
    return d, rc, time.time() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--L-dx", type=int, default=150)
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--schemes", nargs="+", default=SCHEMES, choices=SCHEMES)
    ap.add_argument("--Re", type=float, nargs="+", default=RES)
    ap.add_argument("--jobs", type=int, default=2, help="runs at a time")
    ap.add_argument("--threads", type=int, default=1, help="threads per run")
    args = ap.parse_args(argv)
    (HERE / "runs").mkdir(exist_ok=True)
    # the cheapest schemes first, so that results arrive early
    order = {"sps": 0, "delta_les": 1, "ql_delta_les": 2}
    jobs = sorted(((s, Re) for s in args.schemes for Re in args.Re), key=lambda j: order[j[0]])

    def go(job):
        s, Re = job
        log = HERE / "runs" / f"{s}_Re{Re:g}_Ldx{args.L_dx}.log"
        return run_one(s, Re, args.L_dx, args.t_end, args.threads, log)

    with ThreadPoolExecutor(args.jobs) as pool:
        for d, rc, wall in pool.map(go, jobs):
            print(f"{d.name}: exit {rc}, {wall:.0f} s", flush=True)


if __name__ == "__main__":
    main()
