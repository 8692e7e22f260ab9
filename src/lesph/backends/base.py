"""The interface every backend implements (:class:`Backend`).

A backend owns where the particle arrays live and how bodies run on them: array allocation,
the launch of a :class:`lesph.gather.Body` over n items, reductions in a fixed order (sum, max,
min), the sort of particles by cell, permutations, and copies between host and device.  The
rest of lesph receives a backend as a value (``Simulation`` makes it from ``numerics.backend``)
and never imports a launcher, ``prange`` or ``numba.cuda``.

Determinism contract: ``launch`` writes each output slot once from a fixed-order computation
(bodies are gathers, no atomics), and the reductions sum in an order fixed by the array's
shape, so results are bitwise independent of the thread count.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np



class BackendUnavailable(RuntimeError):
    """The backend named cannot run on this machine (the message says why)."""

class Backend(ABC):
    """Array allocation, kernel launch, fixed-order reductions, cell sort, host/device copies."""

    name = ""

    threads = 1

    def __init__(self):
        # wall seconds per stage (Body.stage), accumulated by launch: the per-stage breakdown of
        # ``lesph bench``; a backend with asynchronous launches must time with its own events
        self.stage_seconds: dict[str, float] = {}

    # ------------------------------------------------------------------ arrays
    @abstractmethod
    def empty(self, shape, dtype=np.float64):
        """Uninitialised array of the given shape on the backend's device."""

    @abstractmethod
    def zeros(self, shape, dtype=np.float64):
        """Zero-filled array on the backend's device."""

    @abstractmethod
    def copy(self, a):
        """A new array with the values of ``a`` (same device)."""

    @abstractmethod
    def copyto(self, dst, src) -> None:
        """dst[...] = src (both on the device)."""

    @abstractmethod
    def permute(self, a, order):
        """New contiguous array whose last axis is a[..., order]."""

    @abstractmethod
    def to_device(self, a):
        """A host array's values on the device (the same array where host is the device)."""

    @abstractmethod
    def to_host(self, a) -> np.ndarray:
        """A device array's values as a host NumPy array."""

    @abstractmethod
    def constant(self, a):
        """A small host array of constants (box edges, periodic flags) as kernels take it;
        a backend with a device memory copies each distinct value once."""

    @abstractmethod
    def arange(self, n: int):
        """0, 1, ..., n-1 as an int64 device array."""

    # ------------------------------------------------------------------ kernels
    @abstractmethod
    def launch(self, body, n: int, P, O) -> None:
        """Run ``body(i, P, O)`` for i = 0 .. n-1 (in any order, concurrently)."""

    # ------------------------------------------------------------------ reductions
    @abstractmethod
    def sum(self, a, axis=None):
        """Sum in an order fixed by the shape (bitwise reproducible)."""

    @abstractmethod
    def max(self, a) -> float:
        """Largest element (0-size: -inf)."""

    @abstractmethod
    def min(self, a) -> float:
        """Smallest element (0-size: inf)."""

    @abstractmethod
    def max_norm(self, v) -> float:
        """max_i |v[:, i]| of a (DIM, n) vector field (0 for n = 0)."""

    # ------------------------------------------------------------------ cells
    @abstractmethod
    def sort_cells(self, x, lo, inv_cs, nc, key=None):
        """Sort of the particles by cell (cells numbered x-fastest), within a cell by ``key``
        (an int64 per particle, all distinct; None: the particle index).

        Returns (order, cell_start, coords): particle indices cell after cell (within a cell in
        increasing key), the first slot of each cell (length ncell + 1), and each particle's
        integer cell coordinates (DIM, n).  With the permanent particle id as the key, the
        order depends on the positions and ids only, not on how the particles are stored: the
        neighbour order of a particle is then the same on any number of processes."""

    def synchronize(self) -> None:
        """Wait for every launched kernel (a no-op where launches are synchronous)."""

    def describe(self) -> str:
        """One line naming the backend and its device, for logs and benchmark records."""
        return f"{self.name}, {self.threads} thread{'s' if self.threads != 1 else ''}"

    # ------------------------------------------------------------------ threads
    def set_threads(self, n: int) -> int:
        """Use n worker threads (0: all); returns the number in use (1 where not applicable)."""
        return 1
