"""The machine's own ceilings for the roofline of docs/performance.md: floating-point rate and
memory bandwidth, measured with Numba (the compiler lesph's kernels go through).

    python benchmarks/machine.py [--json benchmarks/out/machine.json]

* FLOP rate: 8 independent multiply-add chains per element over an L1-resident array, so that
  LLVM vectorises across elements and the FMA pipes stay busy; 2 flops per FMA.
* Division and square-root rate: four independent chains of 1/sqrt(v + 1) per element
  (vectorised), counted as one division and one square root each.
* Bandwidth: STREAM triad a = b + s c on arrays of 2^25 doubles (768 MiB in all), counting
  24 bytes per element (reads of b and c, write of a).
Each figure is the best of several repetitions, for 1 thread and for all threads.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numba as nb
import numpy as np

# no reassociation: it would let LLVM fold each chain of multiply-adds into one
FAST = {"contract"}


@nb.njit(fastmath=FAST, parallel=True)
def _fma_chains(y, reps):
    n = y.shape[0]
    nblk = y.shape[1]
    for b in nb.prange(nblk):
        for _ in range(reps):
            for i in range(n):
                v0 = y[i, b]
                v1 = v0 + 1.0
                v2 = v0 + 2.0
                v3 = v0 + 3.0
                v4 = v0 + 4.0
                v5 = v0 + 5.0
                v6 = v0 + 6.0
                v7 = v0 + 7.0
                for _k in range(8):
                    v0 = v0 * 0.999999 + 1e-7
                    v1 = v1 * 0.999999 + 1e-7
                    v2 = v2 * 0.999999 + 1e-7
                    v3 = v3 * 0.999999 + 1e-7
                    v4 = v4 * 0.999999 + 1e-7
                    v5 = v5 * 0.999999 + 1e-7
                    v6 = v6 * 0.999999 + 1e-7
                    v7 = v7 * 0.999999 + 1e-7
                y[i, b] = v0 + v1 + v2 + v3 + v4 + v5 + v6 + v7


@nb.njit(fastmath=FAST, parallel=True)
def _div_sqrt(y, reps):
    n = y.shape[0]
    for b in nb.prange(y.shape[1]):
        for _ in range(reps):
            for i in range(n):
                v0 = y[i, b]
                v1 = v0 + 1.0
                v2 = v0 + 2.0
                v3 = v0 + 3.0
                for _k in range(4):
                    v0 = 1.0 / np.sqrt(v0 + 1.0)
                    v1 = 1.0 / np.sqrt(v1 + 1.0)
                    v2 = 1.0 / np.sqrt(v2 + 1.0)
                    v3 = 1.0 / np.sqrt(v3 + 1.0)
                y[i, b] = v0 + v1 + v2 + v3


@nb.njit(fastmath=FAST, parallel=True)
def _triad(a, b, c, s):
    for i in nb.prange(a.size):
        a[i] = b[i] + s * c[i]


def flop_rate(threads: int, reps: int = 2000) -> float:
    nb.set_num_threads(threads)
    n = 512                                   # 4 KiB per block: in L1
    y = np.random.default_rng(0).uniform(0.5, 1.5, (n, 16 * threads)).copy(order="F")
    _fma_chains(y, 1)
    best = 0.0
    flops = 2.0 * 8 * 8 * n * y.shape[1] * reps + 7.0 * n * y.shape[1] * reps
    for _ in range(5):
        t0 = time.perf_counter()
        _fma_chains(y, reps)
        best = max(best, flops / (time.perf_counter() - t0))
    return best


def div_sqrt_rate(threads: int, reps: int = 500) -> float:
    """Square roots plus divisions per second (each 1/sqrt(v + 1) counts as one of each)."""
    nb.set_num_threads(threads)
    n = 512
    y = np.random.default_rng(0).uniform(0.5, 1.5, (n, 16 * threads)).copy(order="F")
    _div_sqrt(y, 1)
    ops = 2.0 * 4 * 4 * n * y.shape[1] * reps
    best = 0.0
    for _ in range(5):
        t0 = time.perf_counter()
        _div_sqrt(y, reps)
        best = max(best, ops / (time.perf_counter() - t0))
    return best


def bandwidth(threads: int, n: int = 1 << 25) -> float:
    nb.set_num_threads(threads)
    a, b, c = np.zeros(n), np.ones(n), np.full(n, 2.0)
    _triad(a, b, c, 3.0)
    best = 0.0
    for _ in range(7):
        t0 = time.perf_counter()
        _triad(a, b, c, 3.0)
        best = max(best, 24.0 * n / (time.perf_counter() - t0))
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", type=Path,
                    default=Path(__file__).resolve().parent / "out" / "machine.json")
    a = ap.parse_args(argv)
    all_threads = nb.config.NUMBA_NUM_THREADS
    doc = {"loadavg_1min": os.getloadavg()[0], "threads": {}}
    for t in sorted({1, all_threads}):
        f, d, bw = flop_rate(t), div_sqrt_rate(t), bandwidth(t)
        doc["threads"][t] = {"gflops": f / 1e9, "g_div_or_sqrt_per_s": d / 1e9,
                             "triad_gb_per_s": bw / 1e9}
        print(f"{t} thread(s): {f / 1e9:6.1f} GFLOP/s (FMA chains, vectorised),  "
              f"{d / 1e9:5.2f} G div-or-sqrt/s,  {bw / 1e9:5.1f} GB/s (STREAM triad)", flush=True)
    doc["loadavg_1min_after"] = os.getloadavg()[0]
    a.json.parent.mkdir(parents=True, exist_ok=True)
    a.json.write_text(json.dumps(doc, indent=2) + "\n")
    print(f"load average {doc['loadavg_1min']:.2f} -> {doc['loadavg_1min_after']:.2f}; "
          f"wrote {a.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
