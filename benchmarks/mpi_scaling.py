"""MPI scaling on this machine: ql_delta_les in 2D at N = 360 000 (the 8 x 8 Taylor-Green array,
lattice start, L/dx = 600), as

    A  one process, 2 Numba threads        (the threaded baseline)
    B  2 MPI ranks, 1 thread each
    C  one process, 1 thread

timed over the same steps after a warm-up, interleaved over ``--repeats`` rounds; medians.
Reports the wall time per step (and per particle), the communication time per step and its
share (time inside MPI calls, waiting included), the halo of each rank and the bytes it sends
per halo refresh, and the ratios B/A (the issue asks >= 0.9 of the threaded speed) and C/B
(>= 1.7).

    python benchmarks/mpi_scaling.py [--L-dx 600] [--steps 8] [--repeats 3]
        [--json benchmarks/results/mpi_scaling.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MPIEXEC = Path(sys.executable).parent / "mpiexec"
CONFIGS = {"A: 1 process x 2 threads": (0, 2), "B: 2 ranks x 1 thread": (2, 1),
           "C: 1 process x 1 thread": (0, 1)}


def worker(L_dx: int, threads: int, steps: int, warm: int, dim: int = 2) -> None:
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation
    case = ({"case": "taylor_green",
             "taylor_green": {"L_dx": L_dx, "cells": 8, "start": "lattice"}} if dim == 2 else
            {"case": "taylor_green_3d", "taylor_green_3d": {"L_dx": L_dx}})
    params = resolve(case | {"scheme": "ql_delta_les", "numerics": {"threads": threads},
                             "time": {"t_end": 1e3}})
    sim = Simulation(params)
    sim.initialise()
    c = sim.comm
    for _ in range(warm):
        sim.step()
    c.barrier()
    t0, s0 = time.perf_counter(), c.seconds
    builds0 = sim.nlist.builds
    h = sim.halo
    r0, b0 = getattr(h, "refreshes", 0), getattr(h, "refresh_bytes", 0)
    for _ in range(steps):
        sim.step()
    c.barrier()
    wall = (time.perf_counter() - t0) / steps
    mine = {"comm_s_per_step": (c.seconds - s0) / steps, "n": sim.state.n}
    if sim.decomposed:
        mine |= {"owned": h.n_own, "halo": h.n_loc - h.n_own, "neighbours": len(h.neighbours),
                 "send_per_neighbour": {q: int(i.size) for q, i in h.send_idx.items()},
                 "refreshes_per_step": (h.refreshes - r0) / steps,
                 "bytes_per_step": (h.refresh_bytes - b0) / steps,
                 "migrations": h.migrations}
    ranks = c.allgather(mine) if sim.decomposed else [mine]
    if c.rank == 0:
        N = sum(r["owned"] for r in ranks) if sim.decomposed else ranks[0]["n"]
        print(json.dumps({"N": N, "wall_s_per_step": wall, "ns_per_particle_step":
                          1e9 * wall / N, "table_builds": sim.nlist.builds - builds0,
                          "ranks": ranks}), flush=True)


def measure(ranks: int, threads: int, args) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--threads",
           str(threads), "--L-dx", str(args.L_dx), "--steps", str(args.steps), "--warm",
           str(args.warm)]
    if ranks:
        cmd = [str(MPIEXEC), "-n", str(ranks)] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=3600)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{r.stderr}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--L-dx", type=int, default=600)
    p.add_argument("--steps", type=int, default=8)
    p.add_argument("--warm", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--dim", type=int, default=2, choices=(2, 3), help=argparse.SUPPRESS)
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--json", default=str(HERE / "results" / "mpi_scaling.json"))
    args = p.parse_args()
    if args.worker:
        worker(args.L_dx, args.threads, args.steps, args.warm, args.dim)
        return
    runs = {k: [] for k in CONFIGS}
    for rep in range(args.repeats):
        for name, (ranks, threads) in CONFIGS.items():
            m = measure(ranks, threads, args)
            runs[name].append(m)
            print(f"round {rep + 1}: {name}: {m['wall_s_per_step']:.3f} s/step", flush=True)
    med = {k: statistics.median(m["wall_s_per_step"] for m in v) for k, v in runs.items()}
    A, B, C = (med[k] for k in CONFIGS)
    b = runs["B: 2 ranks x 1 thread"]
    comm = statistics.median(max(r["comm_s_per_step"] for r in m["ranks"]) for m in b)
    out = {"command": "python benchmarks/mpi_scaling.py " + " ".join(sys.argv[1:]),
           "L_dx": args.L_dx, "steps": args.steps, "repeats": args.repeats,
           "median_s_per_step": med, "speed_B_over_A": A / B, "speedup_B_over_C": C / B,
           "comm_s_per_step_B": comm, "comm_share_B": comm / B, "runs": runs}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(out, indent=1) + "\n")
    N = b[0]["N"]
    print(f"\nN = {N}; median s/step: " + ", ".join(f"{k} {v:.3f}" for k, v in med.items()))
    print(f"B against A (speed): {A / B:.3f}; B against C (speed-up): {C / B:.3f}; "
          f"communication {comm:.3f} s/step = {100 * comm / B:.1f} % of B's step")
    for r, rr in enumerate(b[0]["ranks"]):
        print(f"rank {r}: {rr['owned']} owned, {rr['halo']} halo "
              f"({100 * rr['halo'] / rr['owned']:.1f} %), {rr['neighbours']} neighbour rank(s), "
              f"{rr['refreshes_per_step']:.0f} refreshes and "
              f"{rr['bytes_per_step'] / 1e6:.2f} MB sent per step")
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
