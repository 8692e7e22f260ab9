"""A cost model of lesph's MPI runs, fitted to what benchmarks/mpi_scaling.py measured on this
machine and projected to 64-1024 ranks for the seed's L/dx = 1200 in 2D and a 256^3 box in 3D.

    t_step(P) = c N_max + h H + t0 + n_r (n_q alpha + S/beta + 2 S/gamma)
                + n_a alpha_a ceil(log2 P)

c        compute per particle per step on one core (measured: C of mpi_scaling; 3D from
         benchmarks/results/bench_ql_delta_les_3d.json, 1 thread)
h        the work per step of a halo particle on the rank that holds the copy: the cell sort,
         the Runge-Kutta updates and the wrap run over all local particles (measured: those
         stages of benchmarks/results/mpi_cpu_after_1.json, 2D, 1 thread; 3D taken 1.5 times
         that, for three components instead of two)
t0       fixed cost of a step (Python, launches, reductions in one process): measured on a
         small run (``--t0-L-dx``)
n_r      halo refreshes per step (measured, 8 for ql_delta_les: two gathers read neighbours'
         fields per right-hand side), n_q the neighbour ranks (benchmarks/halo_share.py)
S        bytes a rank sends per refresh = H(P) b / n_r, H the halo particles of a rank
         (halo share from halo_share.py), b the bytes per halo particle per step (measured)
alpha, beta, alpha_a   a cluster's point-to-point latency and bandwidth and the per-stage
         latency of an allreduce (assumed: EDR InfiniBand, stated below)
gamma    the speed of packing and unpacking the halo in NumPy (measured here)
n_a      allreduces per step (counted: dt limits, skin checks, health, budget sums, signals)

The compute term is that of the largest block (blocks differ by one cell layer where the
cells do not divide evenly: halo_share.py's "largest block / mean").
Efficiency E(P) = (c N + t0) / (P t_step(P)).  Overlap of communication with computation is
not modelled (lesph does not overlap yet).

    python benchmarks/cost_model.py [--scaling benchmarks/results/mpi_scaling.json]
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from halo_share import shares  # noqa: E402

ALPHA = 1.5e-6       # s, MPI point-to-point latency on EDR InfiniBand (typical)
BETA = 12e9          # B/s, its bandwidth (100 Gb/s)
ALPHA_A = 3e-6       # s per stage of a tree allreduce
N_ALLREDUCE = 16     # per step: 4 stage skin checks, 3 dt limits, 4 budget sums, eddy-viscosity
                     # max, health, signal, wall clock, migration check


def packing_speed(nbytes: int = 4_000_000) -> float:
    """Bytes per second of a halo pack (gather by index) plus unpack (slice store) in NumPy."""
    n = nbytes // 8
    a = np.random.default_rng(0).normal(size=(6, 4 * n // 6))
    idx = np.sort(np.random.default_rng(1).choice(a.shape[1], n // 6, replace=False))
    b = np.empty((6, idx.size))
    best = math.inf
    for _ in range(5):
        t0 = time.perf_counter()
        b[...] = a[:, idx]
        a[:, :idx.size] = b
        best = min(best, time.perf_counter() - t0)
    return 2 * b.nbytes / best


def fixed_cost(L_dx: int) -> tuple[float, int]:
    """(s per step, N) of a small one-thread run: the step's cost that does not scale with N."""
    r = subprocess.run([sys.executable, str(HERE / "mpi_scaling.py"), "--worker", "--threads",
                        "1", "--L-dx", str(L_dx), "--steps", "40", "--warm", "5"],
                       capture_output=True, text=True, timeout=600)
    m = json.loads(r.stdout.strip().splitlines()[-1])
    return m["wall_s_per_step"], m["N"]


def halo_bytes_3d(L_dx: int) -> float:
    """Bytes sent per halo particle per step in 3D: a few steps of taylor_green_3d, 2 ranks."""
    r = subprocess.run([str(Path(sys.executable).parent / "mpiexec"), "-n", "2",
                        sys.executable, str(HERE / "mpi_scaling.py"), "--worker", "--threads",
                        "1", "--L-dx", str(L_dx), "--steps", "2", "--warm", "1", "--dim", "3"],
                       capture_output=True, text=True, timeout=900)
    m = json.loads(r.stdout.strip().splitlines()[-1])
    return float(np.median([q["bytes_per_step"] / q["halo"] for q in m["ranks"]]))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scaling", default=str(HERE / "results" / "mpi_scaling.json"))
    ap.add_argument("--t0-L-dx", type=int, default=40)
    ap.add_argument("--L-dx-3d", type=int, default=40, help="3D run that measures the halo "
                    "bytes per particle (2 ranks)")
    args = ap.parse_args()
    sc = json.loads(Path(args.scaling).read_text())
    med = sc["median_s_per_step"]
    N = sc["runs"]["B: 2 ranks x 1 thread"][0]["N"]
    c2 = med["C: 1 process x 1 thread"] / N
    ranks = [r for m in sc["runs"]["B: 2 ranks x 1 thread"] for r in m["ranks"]]
    b = float(np.median([r["bytes_per_step"] / r["halo"] for r in ranks]))
    n_r = float(np.median([r["refreshes_per_step"] for r in ranks]))
    t_small, n_small = fixed_cost(args.t0_L_dx)
    t0 = max(t_small - c2 * n_small, 0.0)
    gamma = packing_speed()
    bench3 = json.loads((HERE / "results" / "bench_ql_delta_les_3d.json").read_text())
    c3 = next(p["us_per_particle_step"] * 1e-6 for p in bench3["results"]
              if p["N"] == 1_000_000 and p["threads"] == 1)
    b3 = halo_bytes_3d(args.L_dx_3d)
    stages = next(r for r in json.loads((HERE / "results" / "mpi_cpu_after_1.json")
                                        .read_text())["results"] if r["threads"] == 1)
    h2 = 1e-6 * sum(v for k, v in stages["stage_us_per_particle_per_step"].items()
                    if k.startswith(("neighbours.sort", "integrators.update", "domain.wrap")))
    print(f"measured here: c = {1e6 * c2:.2f} us/particle/step (2D, 1 core), "
          f"{1e6 * c3:.1f} (3D); t0 = {1e3 * t0:.1f} ms/step (from {n_small} particles, "
          f"{1e3 * t_small:.1f} ms/step); b = {b:.0f} B per halo particle per step in "
          f"{n_r:.0f} refreshes (3D: {b3:.0f} B); packing {gamma / 1e9:.2f} GB/s; h = "
          f"{1e9 * h2:.0f} ns per halo particle per step (2D)")
    print(f"assumed network: alpha = {ALPHA * 1e6:g} us, beta = {BETA / 1e9:g} GB/s, "
          f"allreduce {ALPHA_A * 1e6:g} us per stage, {N_ALLREDUCE} allreduces per step\n")
    print("| case | ranks | particles per rank | halo / owned | compute (ms) | halo work (ms) | "
          "fixed (ms) | communication (ms) | step (ms) | efficiency |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    rows = []
    for label, L_dx, dim, c, Ps in (("2D, L/dx = 1200", 1200, 2, c2, (64, 128, 256, 512, 1024)),
                                    ("3D, 256^3", 256, 3, c3 * 1.0, (64, 128, 256, 512, 1024))):
        Nt = L_dx ** dim
        bb, h = (b, h2) if dim == 2 else (b3, 1.5 * h2)
        for P in Ps:
            s = shares(L_dx, dim, P)
            H = s["halo_share_max"] * Nt / P
            S = H * bb / n_r
            comm = n_r * (s["neighbours_max"] * ALPHA + S / BETA + 2 * S / gamma) \
                + N_ALLREDUCE * ALPHA_A * math.ceil(math.log2(P))
            comp = c * s["imbalance"] * Nt / P       # the largest block sets the pace
            step = comp + h * H + t0 + comm
            eff = (c * Nt + t0) / (P * step)
            rows.append({"case": label, "ranks": P, "step_s": step, "efficiency": eff})
            print(f"| {label} | {P} | {Nt / P:,.0f} | {100 * s['halo_share_max']:.0f} % | "
                  f"{1e3 * comp:.2f} | {1e3 * h * H:.2f} | {1e3 * t0:.1f} | {1e3 * comm:.2f} | "
                  f"{1e3 * step:.2f} | {100 * eff:.0f} % |")
    out = HERE / "results" / "cost_model.json"
    out.write_text(json.dumps({"c2": c2, "c3": c3, "h2": h2, "t0": t0, "b": b, "b3": b3,
                               "n_r": n_r,
                               "gamma": gamma, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
