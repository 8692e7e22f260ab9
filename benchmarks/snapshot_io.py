"""Snapshots under MPI at the seed's largest 2D size (N = 1.44 M, L/dx = 1200): one .vtp
gathered on rank 0 against one piece per rank plus a .pvtp index (what lesph writes, being the
faster), with as many fields as a ql_delta_les snapshot, ``--repeats`` interleaved rounds;
medians of the slowest rank's time.

    mpiexec -n 2 python benchmarks/snapshot_io.py [--N 1440000] [--repeats 3] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from lesph import io
from lesph.backends import make
from lesph.domain import Box
from lesph.neighbours import NeighbourList
from lesph.parallel import comm
from lesph.parallel.decomposition import Decomposition

FIELDS = {"velocity": 2, "rho": 1, "m": 1, "id": 1, "p": 1, "V": 1, "nu_T": 1, "nu_delta": 1,
          "shift": 2}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--N", type=int, default=1_440_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    c = comm()
    be = make("cpu", 1)
    box = Box((0.0, 0.0), (1.0, 1.0), (True, True))
    dec = Decomposition(c, be, box, NeighbourList(box, 4 / 1200, 0.5 / 1200, be))
    rng = np.random.default_rng(c.rank)
    ids = np.arange(c.rank, args.N, c.size, dtype=np.int64)
    n = ids.size
    dec.n_own = dec.n_loc = n
    fields = {k: (ids.copy() if k == "id" else rng.normal(size=(v, n) if v > 1 else n))
              for k, v in FIELDS.items()}
    x = rng.uniform(0, 1, (2, n))
    tmp = Path(args.out or tempfile.mkdtemp(prefix="lesph-io-"))
    tmp = Path(c.bcast(str(tmp)))
    times = {"one .vtp on rank 0": [], "pieces + .pvtp": []}
    for rep in range(args.repeats):
        c.barrier()
        t0 = time.perf_counter()
        every = dec.gather(fields | {"_points": x}, ids)
        if c.rank == 0:
            pts = every.pop("_points")
            io.write_vtp(tmp / f"one_{rep}.vtp", pts, every, time=0.0)
        c.barrier()
        times["one .vtp on rank 0"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        piece = f"piece_{rep}_{c.rank:04d}.vtp"
        io.write_vtp(tmp / piece, x, fields, time=0.0)
        if c.rank == 0:
            io.write_pvtp(tmp / f"snap_{rep}.pvtp",
                          [f"piece_{rep}_{r:04d}.vtp" for r in range(c.size)], fields, 2, 0.0)
        c.barrier()
        times["pieces + .pvtp"].append(time.perf_counter() - t0)
    if c.rank == 0:
        size = sum(p.stat().st_size for p in tmp.glob("one_0.vtp"))
        out = {"N": args.N, "ranks": c.size, "median_s": {k: statistics.median(v)
                                                          for k, v in times.items()},
               "runs_s": times, "bytes_per_snapshot": size,
               "command": "mpiexec -n %d python benchmarks/snapshot_io.py %s"
                          % (c.size, " ".join(sys.argv[1:]))}
        print(json.dumps(out, indent=1))
        for p in tmp.iterdir():
            p.unlink()
        tmp.rmdir()


if __name__ == "__main__":
    main()
