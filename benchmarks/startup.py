"""Start-up cost: the default case run twice with a fresh Numba cache directory.

    python benchmarks/startup.py [--json benchmarks/out/startup.json]

The first run compiles every kernel it uses and writes them to the cache; the second loads
them.  Each run is ``lesph run`` of the default case stopped after one step
(``time.max_steps = 1``), timed from process start to exit.  Its start-up is that wall time
less the time between its first and last time-series rows (the run's own clock, ``wall_s``):
imports, kernel loading or compiling, set-up and the initial output, i.e. the time until it
starts computing (issue 5 asks for < 5 s on the second run).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def one_run(cache: Path, out: Path) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "lesph", "run", "--quiet", "--out", str(out),
                        "--set", "time.max_steps=1"], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"lesph run failed:\n{r.stderr[-2000:]}")
    with open(out / "timeseries.csv") as f:
        rows = list(csv.DictReader(f))
    stepping = float(rows[-1]["wall_s"]) - float(rows[0]["wall_s"])
    return {"process_wall_s": wall, "stepping_s": stepping, "startup_s": wall - stepping}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", type=Path,
                    default=Path(__file__).resolve().parent / "out" / "startup.json")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as td:
        td = Path(td)
        cold = one_run(td / "cache", td / "run1")
        warm = one_run(td / "cache", td / "run2")
    doc = {"cold_cache": cold, "warm_cache": warm, "loadavg_1min": os.getloadavg()[0]}
    for k, v in (("first run (cold cache)", cold), ("second run (warm cache)", warm)):
        print(f"{k}: process {v['process_wall_s']:.1f} s, of which stepping "
              f"{v['stepping_s']:.2f} s: start-up {v['startup_s']:.1f} s")
    a.json.parent.mkdir(parents=True, exist_ok=True)
    a.json.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"wrote {a.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
