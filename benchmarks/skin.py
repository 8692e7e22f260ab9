"""Neighbour-table policy: rebuild per RK stage (skin 0) or reuse with a Verlet skin.

    python benchmarks/skin.py [--scheme ql_delta_les] [--L-dx 300] [--threads 1] [--steps 12]
                              [--rounds 3] [--state RUN_DIR] [--lookaheads 1.25]
                              [--json benchmarks/out/skin.json]

For each skin (units of dx) it times RK4 steps of the 8x8 Taylor-Green case (Re = 1e4, lattice
perturbed by +-0.3 dx: a perfect lattice makes the cutoff test unrealistically predictable), or
with ``--state`` of the last checkpoint of a run (e.g. decaying turbulence at tU/L = 2; the
run directory is only read), and reports the median wall time per particle per step, neighbour
builds per step (and how many of them came mid-step, without the reordering by cell), the
mean table length and the table's size.  ``--lookaheads 0,1.25`` also varies
``lesph.simulation.LOOKAHEAD`` (0: the table is rebuilt at a step's start only once it has
expired, so a table that expires within every step is always rebuilt mid-step and the particles
are never reordered; on a checkpoint of such a run the storage order is the run's).  The
points are interleaved over several rounds so that a change of machine load affects all of them
alike.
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
    ap.add_argument("--state", help="a run directory whose last checkpoint is the state")
    ap.add_argument("--lookaheads", default="1.25",
                    help="values of lesph.simulation.LOOKAHEAD (comma-separated)")
    a = ap.parse_args()
    from lesph import simulation
    from lesph.bench import _state_params, load_state
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation
    points = [(float(s), float(la)) for s in a.skins.split(",")
              for la in a.lookaheads.split(",")]
    sims = {}
    for s, la in points:
        simulation.LOOKAHEAD = la
        if a.state:
            p = _state_params(a.state, a.scheme, a.threads, "cpu")
            p["numerics"]["neighbour_skin"] = s
            sim = Simulation(p)
            load_state(sim, a.state)
        else:
            p = resolve({"scheme": a.scheme,
                         "taylor_green": {"cells": 8, "Re": 1e4, "L_dx": a.L_dx,
                                          "start": "lattice", "perturb": a.perturb},
                         "numerics": {"threads": a.threads, "neighbour_skin": s}})
            sim = Simulation(p)
            sim.initialise()
        sim.step()
        sims[s, la] = sim
    times = {p: [] for p in points}
    builds = {p: [0, 0, 0] for p in points}
    for _ in range(a.rounds):
        for s, sim in sims.items():
            simulation.LOOKAHEAD = s[1]
            b0, m0 = sim.nlist.builds, sim.mid_step_builds
            for _ in range(a.steps):
                t0 = time.perf_counter()
                sim.step()
                times[s].append(time.perf_counter() - t0)
            builds[s][0] += sim.nlist.builds - b0
            builds[s][1] += a.steps
            builds[s][2] += sim.mid_step_builds - m0
    n = next(iter(sims.values())).state.n
    out = []
    print(f"N = {n}, threads = {a.threads}, load average {os.getloadavg()[0]:.2f}")
    print(f"{'skin/dx':>8} {'lookahead':>9} {'us/particle/step':>17} {'builds/step':>12} "
          f"{'mid-step':>9} {'mean table':>11} {'table':>10}")
    for p in points:
        med = float(np.median(times[p])) / n * 1e6
        bps = builds[p][0] / builds[p][1]
        mid = builds[p][2] / builds[p][1]
        mean_nb = float(sims[p].nlist.count.mean())
        table_bytes = sims[p].nlist.nbr.nbytes / n
        out.append({"skin_dx": p[0], "lookahead": p[1], "us_per_particle_step": med,
                    "builds_per_step": bps, "mid_step_builds_per_step": mid,
                    "mean_table_length": mean_nb, "table_bytes_per_particle": table_bytes})
        print(f"{p[0]:>8.2f} {p[1]:>9.2f} {med:>17.3f} {bps:>12.2f} {mid:>9.2f} "
              f"{mean_nb:>11.1f} {table_bytes:>8.0f} B")
    a.json.parent.mkdir(parents=True, exist_ok=True)
    a.json.write_text(json.dumps({"scheme": a.scheme, "N": n, "threads": a.threads,
                                  "perturb": a.perturb, "state": a.state, "results": out,
                                  "loadavg": os.getloadavg()[0]}, indent=2) + "\n")


if __name__ == "__main__":
    main()
