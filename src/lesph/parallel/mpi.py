"""The MPI communicator of a run (mpi4py): the only module of lesph that imports it.

Every reduction that decides something (a time step, a neighbour rebuild, a blow-up, a
checkpoint, a stop on a signal) is an allreduce, so all ranks take the same decision at the
same step.  Sums are exact (:mod:`lesph.exactsum`): their integer accumulators are added by
MPI as integers, so a global sum is the same bits for any number of ranks.
"""

from __future__ import annotations

import time

import numpy as np
from mpi4py import MPI


class MpiComm:
    """MPI_COMM_WORLD with the operations a run needs; ``seconds`` accumulates the wall time
    spent in communication (for the time per step and its share)."""

    parallel = True        # started by mpiexec: the run is decomposed (1 rank included)

    def __init__(self, comm=None):
        self.c = comm or MPI.COMM_WORLD
        self.rank = self.c.Get_rank()
        self.size = self.c.Get_size()
        self.seconds = 0.0

    def _timed(self, f, *a, **k):
        t0 = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            self.seconds += time.perf_counter() - t0

    # ------------------------------------------------------------------ decisions and scalars
    def _extreme(self, v, sign: float):
        """sign * max over the ranks of sign * v, NaN if any rank's v is NaN (as NumPy's max
        and min; MPI's MAX would drop a NaN or keep it depending on which rank holds it)."""
        nan = v != v
        send = np.array([1.0 if nan else 0.0, -np.inf if nan else sign * float(v)])
        out = np.empty(2)
        self._timed(self.c.Allreduce, send, out, op=MPI.MAX)
        return np.nan if out[0] else sign * float(out[1])

    def max(self, v):
        return self._extreme(v, 1.0)

    def min(self, v):
        return self._extreme(v, -1.0)

    def any(self, flag: bool) -> bool:
        return bool(self._timed(self.c.allreduce, bool(flag), op=MPI.LOR))

    def bcast(self, obj):
        return self._timed(self.c.bcast, obj, root=0)

    def barrier(self) -> None:
        self._timed(self.c.Barrier)

    def gather(self, obj):
        return self._timed(self.c.gather, obj, root=0)

    def allgather(self, obj):
        return self._timed(self.c.allgather, obj)

    def scatter(self, objs):
        return self._timed(self.c.scatter, objs, root=0)

    def sum_accumulators(self, acc: np.ndarray) -> np.ndarray:
        """Element-wise integer sum over the ranks of exact accumulators (int64)."""
        acc = np.ascontiguousarray(acc, dtype=np.int64)
        out = np.empty_like(acc)
        self._timed(self.c.Allreduce, acc, out, op=MPI.SUM)
        return out

    # ------------------------------------------------------------------ particles
    def alltoallv(self, send: np.ndarray, counts: np.ndarray) -> np.ndarray:
        """Rows of ``send`` (n, k) float64, counts[q] of them (in order) to rank q; returns
        the rows received, rank by rank."""
        t0 = time.perf_counter()
        k = send.shape[1]
        counts = np.asarray(counts, dtype=np.int64)
        rcounts = np.empty_like(counts)
        self.c.Alltoall(counts, rcounts)
        recv = np.empty((int(rcounts.sum()), k))
        sdisp = np.concatenate(([0], np.cumsum(counts)[:-1])) * k
        rdisp = np.concatenate(([0], np.cumsum(rcounts)[:-1])) * k
        self.c.Alltoallv([np.ascontiguousarray(send), counts * k, sdisp, MPI.DOUBLE],
                         [recv, rcounts * k, rdisp, MPI.DOUBLE])
        self.seconds += time.perf_counter() - t0
        return recv

    def exchange(self, sends: dict, recvs: dict) -> None:
        """Point-to-point exchange: ``sends[q]`` (a contiguous array) to rank q and
        ``recvs[q]`` (a preallocated array) filled from rank q, all at once."""
        t0 = time.perf_counter()
        reqs = [self.c.Irecv(b, source=q, tag=7) for q, b in recvs.items()]
        reqs += [self.c.Isend(b, dest=q, tag=7) for q, b in sends.items()]
        MPI.Request.Waitall(reqs)
        self.seconds += time.perf_counter() - t0

    def dims(self, ndim: int) -> list[int]:
        """A balanced Cartesian grid of the ranks (MPI_Dims_create)."""
        return list(MPI.Compute_dims(self.size, [0] * ndim))

    def abort(self, code: int) -> None:
        self.c.Abort(code)
