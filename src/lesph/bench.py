"""``lesph bench``: cost of the right-hand side (RHS) and of the RK4 step, per particle.

Each (size, threads) point runs in its own process so that its peak memory is its own.  The
case is the seed's 8 x 8 Taylor-Green array at Re = 10^4 with L/dx particles per side on a
lattice perturbed by +-0.3 dx (see PERTURB).  Reported per particle: microseconds of wall time per RHS and per step (medians over
``repeats`` RK4 steps, timed inside the steps), microseconds x threads ("core-microseconds"), the share of the step spent in the
neighbour search (cell sort + reordering + table build), and peak resident memory above the
baseline of an interpreter with the kernels compiled.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys

import numpy as np


def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def _peak_bytes() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


# Lattice perturbation (units of dx) of the benchmark case.  On a perfect lattice the cutoff
# test of the pair loops is almost perfectly predicted and the RHS is ~30 % cheaper than on the
# disordered particles of production runs (packed starts, any flow after a short time).
PERTURB = 0.3


def _params(scheme: str, L_dx: int, threads: int):
    from .runconfig import resolve
    return resolve({"case": "taylor_green", "scheme": scheme,
                    "taylor_green": {"cells": 8, "Re": 1e4, "L_dx": L_dx, "perturb": PERTURB},
                    "numerics": {"threads": threads}})


def measure(scheme: str, L_dx: int, threads: int, repeats: int) -> dict:
    """Timings for one size in this process (call in a fresh process for memory figures)."""
    from .simulation import Simulation
    # compile everything on a tiny case first, then take the memory baseline
    warm = Simulation(_params(scheme, 24, threads))
    warm.initialise()
    warm.step()
    del warm
    base = _rss_bytes()
    sim = Simulation(_params(scheme, L_dx, threads))
    sim.initialise()
    n = sim.state.n
    sim.step()

    # every figure is measured inside real RK4 steps (stage arrays, cache state and
    # neighbour rebuilds as in production); step and neighbour times are means over the steps
    # (a rebuild happens every few steps), the RHS time is the median per evaluation
    steps = max(2 * repeats, 6, int(1e6 // n))   # >= ~1e6 particle-steps per figure
    per_step = []
    for _ in range(steps):
        t0 = dict(sim.timers)
        e0, b0 = sim.rhs_evals, sim.nlist.builds
        sim.step()
        per_step.append({k: sim.timers[k] - t0[k] for k in t0} |
                        {"rhs_evals": sim.rhs_evals - e0, "builds": sim.nlist.builds - b0})
    t_step = float(np.mean([p["step"] for p in per_step]))
    t_rhs = float(np.median([p["rhs"] / p["rhs_evals"] for p in per_step]))
    t_nbr = float(np.mean([p["neighbours"] for p in per_step]))
    builds_per_step = float(np.mean([p["builds"] for p in per_step]))
    peak = _peak_bytes() - base
    us = 1e6 / n
    return {
        "scheme": scheme, "L_dx": L_dx, "N": n, "threads": sim.threads,
        "us_per_particle_rhs": t_rhs * us, "us_per_particle_step": t_step * us,
        "core_us_per_particle_rhs": t_rhs * us * sim.threads,
        "core_us_per_particle_step": t_step * us * sim.threads,
        "us_per_particle_neighbours_per_step": t_nbr * us,
        "neighbour_builds_per_step": builds_per_step,
        "neighbour_share_of_step": t_nbr / t_step,
        "mean_neighbours": float(sim.nlist.count.mean()),
        "peak_bytes_per_particle": peak / n,
        "loadavg_1min": os.getloadavg()[0],
    }


def run_bench(scheme: str, sizes, threads, repeats: int, json_path: str) -> list[dict]:
    import numba
    results = []
    hdr = (f"{'N':>8} {'thr':>3} {'us/p RHS':>9} {'us/p step':>9} {'core-us/p RHS':>13} "
           f"{'nbr share':>9} {'builds/step':>11} {'B/particle':>10}")
    print(f"lesph bench: scheme {scheme}, 8x8 Taylor-Green, Re 1e4, lattice perturbed by "
          f"+-{PERTURB} dx; "
          f"load average {os.getloadavg()[0]:.2f}")
    print(hdr)
    for L_dx in sizes:
        for thr in threads:
            thr = thr or numba.config.NUMBA_NUM_THREADS
            cmd = [sys.executable, "-m", "lesph.bench", scheme, str(L_dx), str(thr), str(repeats)]
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                raise RuntimeError(f"benchmark worker failed for L/dx={L_dx}: {r.stderr.strip()}")
            res = json.loads(r.stdout.strip().splitlines()[-1])
            results.append(res)
            print(f"{res['N']:>8} {res['threads']:>3} {res['us_per_particle_rhs']:>9.3f} "
                  f"{res['us_per_particle_step']:>9.3f} {res['core_us_per_particle_rhs']:>13.3f} "
                  f"{res['neighbour_share_of_step']:>9.1%} {res['neighbour_builds_per_step']:>11.2f} "
                  f"{res['peak_bytes_per_particle']:>10.0f}", flush=True)
    from .simulation import versions
    doc = {"benchmark": "lesph bench", "scheme": scheme, "repeats": repeats,
           "versions": versions(), "results": results}
    from .io import atomic_write_text
    atomic_write_text(json_path, json.dumps(doc, indent=2) + "\n")
    print(f"wrote {json_path}")
    return results


if __name__ == "__main__":
    scheme, L_dx, thr, rep = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    print(json.dumps(measure(scheme, L_dx, thr, rep)))
