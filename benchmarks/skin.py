"""Neighbour-table policy: rebuild per RK stage (skin 0) or reuse with a Verlet skin.

    python benchmarks/skin.py [--scheme ql_delta_les] [--L-dx 300] [--threads 1] [--steps 12]
                              [--rounds 3] [--json benchmarks/out/skin.json]

For each skin (units of dx) it times RK4 steps of the 8x8 Taylor-Green case (Re = 1e4, lattice
perturbed by +-0.3 dx: a perfect lattice makes the cutoff test unrealistically predictable) and
reports the median wall time per particle per step, neighbour builds per step and the mean
table length and the peak of the table's size.  The skins are interleaved over several rounds
so that a change of machine load affects all of them alike.
"""

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scheme", default="ql_delta_les")
    ap.add_argument("--L-dx", type=int, default=300)
    ap.add_argument("--json", type=Path,
                    default=Path(__file__).resolve().parent / "out" / "skin.json")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--steps", type=int, default=12)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--skins", default="0,0.5,1.0,1.5")
    ap.add_argument("--perturb", type=float, default=0.3,
                    help="lattice perturbation / dx (disorder like packed particles)")
    a = ap.parse_args()
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation
    skins = [float(s) for s in a.skins.split(",")]
    sims = {}
    for s in skins:
        p = resolve({"scheme": a.scheme, "taylor_green": {"cells": 8, "Re": 1e4, "L_dx": a.L_dx,
                                      "start": "lattice", "perturb": a.perturb},
                     "numerics": {"threads": a.threads, "neighbour_skin": s}})
        sim = Simulation(p)
        sim.initialise()
        sim.step()
        sims[s] = sim
    times = {s: [] for s in skins}
    builds = {s: [0, 0] for s in skins}
    for _ in range(a.rounds):
        for s, sim in sims.items():
            b0 = sim.nlist.builds
            for _ in range(a.steps):
                t0 = time.perf_counter()
                sim.step()
                times[s].append(time.perf_counter() - t0)
            builds[s][0] += sim.nlist.builds - b0
            builds[s][1] += a.steps
    n = next(iter(sims.values())).state.n
    out = []
    print(f"N = {n}, threads = {a.threads}, load average {os.getloadavg()[0]:.2f}")
    print(f"{'skin/dx':>8} {'us/particle/step':>17} {'builds/step':>12} {'mean table':>11} "
          f"{'table':>10}")
    for s in skins:
        med = float(np.median(times[s])) / n * 1e6
        bps = builds[s][0] / builds[s][1]
        mean_nb = float(sims[s].nlist.count.mean())
        table_bytes = sims[s].nlist.nbr.nbytes / n
        out.append({"skin_dx": s, "us_per_particle_step": med, "builds_per_step": bps,
                    "mean_table_length": mean_nb, "table_bytes_per_particle": table_bytes})
        print(f"{s:>8.2f} {med:>17.3f} {bps:>12.2f} {mean_nb:>11.1f} {table_bytes:>8.0f} B")
    a.json.parent.mkdir(parents=True, exist_ok=True)
    a.json.write_text(json.dumps({"scheme": a.scheme, "N": n, "threads": a.threads,
                                  "perturb": a.perturb, "results": out,
                                  "loadavg": os.getloadavg()[0]}, indent=2) + "\n")


if __name__ == "__main__":
    main()
