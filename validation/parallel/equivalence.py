"""Equivalence of MPI runs with one process: 50 steps of ``decaying_turbulence`` (L/dx = 60)
and of ``taylor_green_3d`` (L/dx = 24) for every scheme, in one plain process and on 1, 2, 3
and 4 MPI ranks; the largest difference against the plain process in x, u, rho and the time
series (every column but the wall clock), particles compared by id.

    python validation/parallel/equivalence.py            # writes validation/parallel/equivalence.md

Each rank runs one Numba thread (numerics.threads = 1); on a 2-core machine the 3- and 4-rank
runs share the cores.  The time series are written at every step.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from tempfile import TemporaryDirectory

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tests"))
from parallel.mpirun import differences, lesph  # noqa: E402

SCHEMES = ("ql_delta_les", "delta_les", "sps", "delta_sph")
CASES = {"decaying_turbulence": 60, "taylor_green_3d": 24}
RANKS = (1, 2, 3, 4)
STEPS = 50


def run(ranks: int, case: str, L_dx: int, scheme: str, out: Path) -> float:
    t0 = time.perf_counter()
    r = lesph(ranks, "run", case, "--set", f"{case}.L_dx={L_dx}", "--set", f"scheme={scheme}",
              "--set", f"time.max_steps={STEPS}", "--set", "numerics.threads=1", "--set",
              "output.series_every=1", "--set", "output.snapshot_every=0", "--quiet",
              "--out", out, timeout=3600)
    if r.returncode != 0:
        raise SystemExit(f"{case} {scheme} on {ranks} ranks failed:\n{r.stderr}")
    return time.perf_counter() - t0


def fmt(v: float) -> str:
    return "0 (bitwise)" if v == 0.0 else f"{v:.1e}"


def main() -> None:
    rows, record = [], []
    with TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for case, L_dx in CASES.items():
            for scheme in SCHEMES:
                ref = tmp / f"{case}-{scheme}-serial"
                run(0, case, L_dx, scheme, ref)
                for ranks in RANKS:
                    out = tmp / f"{case}-{scheme}-{ranks}"
                    wall = run(ranks, case, L_dx, scheme, out)
                    d = differences(ref, out)
                    rec = {"case": case, "L_dx": L_dx, "scheme": scheme, "ranks": ranks,
                           "wall_s": round(wall, 2), **d}
                    record.append(rec)
                    print(json.dumps(rec), flush=True)
                    rows.append(f"| {case} | {scheme} | {ranks} | {fmt(d['x'])} | {fmt(d['u'])} "
                                f"| {fmt(d['rho'])} | {fmt(d['series'])} | "
                                f"{'same' if d['steps'] == 0 else 'DIFFERENT'} |")
        # restart across rank counts: 20 steps on 4 ranks, to 40 on 2, to 50 in one process
        case, L_dx, scheme = "decaying_turbulence", CASES["decaying_turbulence"], SCHEMES[0]
        chain = tmp / "chain"
        r = lesph(4, "run", case, "--set", f"{case}.L_dx={L_dx}", "--set", f"scheme={scheme}",
                  "--set", "time.max_steps=20", "--set", "numerics.threads=1", "--set",
                  "output.series_every=1", "--set", "output.snapshot_every=0", "--quiet",
                  "--out", chain, timeout=3600)
        assert r.returncode == 0, r.stderr
        for ranks, steps in ((2, 40), (0, STEPS)):
            r = lesph(ranks, "run", "--restart", chain, "--set", f"time.max_steps={steps}",
                      "--quiet", timeout=3600)
            assert r.returncode == 0, r.stderr
        d = differences(tmp / f"{case}-{scheme}-serial", chain)
        record.append({"case": case, "scheme": scheme, "restart": "4 -> 2 -> 1", **d})
        print(json.dumps(record[-1]), flush=True)
        chain_row = (f"| {case} | {scheme} | 4 → 2 → 1 (restarts at steps 20, 40) | "
                     f"{fmt(d['x'])} | {fmt(d['u'])} | {fmt(d['rho'])} | {fmt(d['series'])} | "
                     f"{'same' if d['steps'] == 0 else 'DIFFERENT'} |")
    text = ["# MPI runs against one process", "",
            f"{STEPS} steps; the largest relative difference against a plain `lesph run` "
            "(max |a - b| / max |a| per array; over every time-series column but wall_s), "
            "particles matched by id.", "",
            "Made by `python validation/parallel/equivalence.py`.", "",
            "| case | scheme | ranks | x | u | rho | time series | steps |",
            "|---|---|---|---|---|---|---|---|", *rows, chain_row, ""]
    (HERE / "equivalence.md").write_text("\n".join(text))
    (HERE / "data").mkdir(exist_ok=True)
    (HERE / "data" / "equivalence.json").write_text(json.dumps(record, indent=1) + "\n")
    print(f"wrote {HERE / 'equivalence.md'}")


if __name__ == "__main__":
    main()
