"""Execution backends: the only modules that compile and launch bodies.

``make(name, threads)`` builds the backend named by ``numerics.backend``: ``"cpu"``
(:mod:`lesph.backends.cpu`, Numba threads) or ``"cuda"`` (:mod:`lesph.backends.cuda`, one
NVIDIA GPU through numba-cuda, an optional dependency: ``pip install -e '.[gpu]'``).  Making a
CUDA backend where no GPU can run raises :class:`BackendUnavailable` with the reason.
"""

from __future__ import annotations

from .base import Backend, BackendUnavailable

NAMES = ("cpu", "cuda")


def require(name: str) -> str:
    """The device backend ``name`` would run on (one line; "" for the CPU); raises
    :class:`BackendUnavailable`, whose message says why, where it cannot run here."""
    if name == "cuda":
        from . import cuda
        return cuda.require()
    return ""


def make(name: str = "cpu", threads: int | None = 0) -> Backend:
    """The backend ``name`` with ``threads`` worker threads (0: all cores; None: leave the
    process's setting as it is)."""
    if name == "cpu":
        from .cpu import CpuBackend
        return CpuBackend(threads)
    if name == "cuda":
        from .cuda import CudaBackend       # raises BackendUnavailable where it cannot run
        return CudaBackend()
    raise ValueError(f"unknown backend {name!r}; available: {', '.join(NAMES)}")


__all__ = ["Backend", "BackendUnavailable", "NAMES", "make", "require"]
