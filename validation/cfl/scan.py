"""Largest stable time step of RK4 for the LES schemes   [docs/physics.md §6.3].

Runs the decaying-turbulence case (8x8 Taylor-Green array on packed particles) at a coarse
resolution for a range of acoustic CFL numbers C_a (dt = C_a h/(c0 + U_max)) and, for the
delta-schemes, of the diffusion constant C_d (dt = C_d h^2 / max nu^delta).  One constant is
scanned with the other limit made non-binding; a run is *stable* when it reaches t_end without the
blow-up check firing (exit 3).  The kinetic energy at t_end is compared with the run at the
smallest time step; after the transition (tU/L ~ 0.5 at this resolution) the flow is chaotic, so
that difference measures accuracy and chaos together, not stability.

    python validation/cfl/scan.py --kind acoustic      # -> results_acoustic_Ldx100.md, data/
    python validation/cfl/scan.py --kind diffusion --t-end 0.3
    python validation/cfl/scan.py --kind acoustic --C-d 0.5 --schemes ql_delta_les delta_les
    python validation/cfl/scan.py --case taylor_green --Re 100 --kind acoustic --C-d 0.5

Each run is a separate `lesph run` process with one thread; `--jobs` of them run at once.
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
LESPH = [sys.executable, "-m", "lesph.cli"]

# (scheme, constant scanned, values, settings that make the other limits non-binding)
SCANS = [
    ("ql_delta_les", "acoustic", [1.0, 1.5, 2.0, 2.5, 3.0], {"ql_delta_les.C_d": None}),
    ("delta_les", "acoustic", [1.0, 1.5, 2.0, 2.5, 3.0], {"delta_les.C_d": None}),
    ("sps", "acoustic", [0.5, 1.0, 1.5, 2.0, 2.5, 3.0], {}),
    ("ql_delta_les", "diffusion", [0.125, 0.25, 0.5, 0.75, 1.0, 1.5], {}),
    ("delta_les", "diffusion", [0.125, 0.25, 0.5, 0.75, 1.0, 1.5], {}),
]


def key_for(scheme: str, kind: str) -> str:
    return "time.cfl_acoustic" if kind == "acoustic" else f"{scheme}.C_d"


def run_one(scheme, kind, value, extra, Re, L_dx, t_end, out, case="decaying_turbulence"):
    run = out / (f"{case}_{scheme}_{kind}_{value:g}_Re{Re:g}_"
                 + "_".join(f"{k.split('.')[-1]}{v:g}" for k, v in extra.items()))
    sets = {"scheme": scheme, f"{case}.Re": Re, f"{case}.L_dx": L_dx,
            "time.t_end": t_end, "output.snapshot_every": t_end, "output.checkpoint_every": t_end,
            "output.series_every": 1, "numerics.threads": 1, **extra, key_for(scheme, kind): value}
    cmd = LESPH + ["run", case, "--quiet", "--out", str(run)]
    for k, v in sets.items():
        cmd += ["--set", f"{k}={v}"]
    if run.exists():
        import shutil
        shutil.rmtree(run)
    proc = subprocess.run(cmd, capture_output=True, text=True)
    rows = list(csv.DictReader(open(run / "timeseries.csv"))) if (run / "timeseries.csv").exists() \
        else []
    last = rows[-1] if rows else {}
    limits = {}
    for r in rows:
        for lim in r["dt_limit"].split(","):
            limits[lim] = limits.get(lim, 0) + 1
    binding = max((k for k in limits if k not in ("snapshot", "t_end")), key=limits.get,
                  default="-")
    return {"scheme": scheme, "kind": kind, "value": value, "Re": Re, "rc": proc.returncode,
            "t": float(last.get("t", 0.0)), "steps": int(last.get("step", 0)),
            "E_K": float(last.get("E_K", "nan")), "binding": binding,
            "err": proc.stderr.strip().splitlines()[-1] if proc.returncode else ""}


def table(res: list[dict], title: str, command: str) -> list[str]:
    """Markdown table of scan results; energies relative to the smallest value of each scan."""
    lines = [title, "", f"Made by `{command}`.", "",
             "| scheme | limit scanned | value | Re | steps | result | E_K(t_end) | dE_K vs "
             "smallest | binding limit |", "|---|---|---|---|---|---|---|---|---|"]
    for r in res:
        ref = min((q for q in res if q["scheme"] == r["scheme"] and q["kind"] == r["kind"]
                   and q["Re"] == r["Re"]), key=lambda q: q["value"])
        ok = r["rc"] == 0
        de = (r["E_K"] - ref["E_K"]) / ref["E_K"] if ok and ref["rc"] == 0 else float("nan")
        verdict = "completed" if ok else (
            f"blow-up at t={r['t']:.3f}" if r["rc"] == 3 else f"error rc={r['rc']}")
        lines.append(f"| {r['scheme']} | {r['kind']} | {r['value']:g} | {r['Re']:g} | {r['steps']}"
                     f" | {verdict} | {r['E_K']:.5f} | {de:+.2e} | {r['binding']} |")
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="decaying_turbulence",
                    choices=["decaying_turbulence", "taylor_green"])
    ap.add_argument("--L-dx", type=int, default=100)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--Re", type=float, nargs="+", default=[1e4, 1e6])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--kind", choices=["acoustic", "diffusion"], required=True,
                    help="which limit to scan")
    ap.add_argument("--schemes", nargs="+", default=None, help="restrict to these schemes")
    ap.add_argument("--acoustic", type=float, default=3.0,
                    help="C_a held fixed during the diffusion scan")
    ap.add_argument("--C-d", type=float, default=10.0,
                    help="C_d held fixed during the acoustic scan (10: the limit never binds)")
    ap.add_argument("--out", type=Path, default=HERE / "runs")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    def fixed(k, e):
        e = {key: (args.C_d if val is None else val) for key, val in e.items()}
        return {**e, **({"time.cfl_acoustic": args.acoustic} if k == "diffusion" else {})}

    jobs = [(s, k, v, fixed(k, e), Re) for s, k, vals, e in SCANS if k == args.kind
             and (args.schemes is None or s in args.schemes) for v in vals for Re in args.Re]
    # compile and pack once before running in parallel
    run_one(*jobs[0][:4], jobs[0][4], args.L_dx, 0.01, args.out / "warmup", args.case)
    with ThreadPoolExecutor(args.jobs) as pool:
        res = list(pool.map(lambda j: run_one(*j, args.L_dx, args.t_end, args.out, args.case),
                            jobs))
    tag = ("tg_" if args.case == "taylor_green" else "") + f"{args.kind}_Ldx{args.L_dx}_t{args.t_end:g}" + (
        f"_Cd{args.C_d:g}" if args.kind == "acoustic" else f"_Ca{args.acoustic:g}") + (
        "_" + "_".join(args.schemes) if args.schemes else "")
    fields = list(res[0])
    data = HERE / "data"
    data.mkdir(exist_ok=True)
    with open(data / f"scan_{tag}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fields)
        w.writeheader()
        w.writerows(res)
    fixed_txt = (f"C_d = {args.C_d:g} held fixed" if args.kind == "acoustic" else
                 f"C_a = {args.acoustic:g} held fixed")
    title = (f"# RK4 time-step scan, {args.case}, L/dx = {args.L_dx}, to tU/L = "
             f"{args.t_end:g}, {fixed_txt}")
    lines = table(res, title, "python validation/cfl/scan.py " + " ".join(sys.argv[1:]))
    (HERE / f"results_{tag}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
