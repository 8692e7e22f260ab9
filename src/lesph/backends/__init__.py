"""Execution backends: the only modules that compile and launch bodies.

``make(name, threads)`` builds the backend named by ``numerics.backend``: ``"cpu"``
(:mod:`lesph.backends.cpu`, Numba threads) or ``"cuda"`` (:mod:`lesph.backends.cuda`, one
NVIDIA GPU through numba-cuda, an optional dependency: ``pip install -e '.[gpu]'``).  Making a
CUDA backend where no GPU can run raises :class:`BackendUnavailable` with the reason.
"""

from __future__ import annotations

from .base import Backend

NAMES = ("cpu", "cuda")


class BackendUnavailable(RuntimeError):
    """The backend named cannot run on this machine (the message says why)."""


def require(name: str) -> None:
    """Raise :class:`BackendUnavailable` (the message says why) unless backend ``name`` can
    run on this machine."""
    if name == "cuda":
        from . import cuda
        ok, why = cuda.device_status()
        if not ok:
            raise BackendUnavailable(f"numerics.backend = 'cuda' cannot run here: {why}")


def make(name: str = "cpu", threads: int | None = 0) -> Backend:
    """The backend ``name`` with ``threads`` worker threads (0: all cores; None: leave the
    process's setting as it is)."""
    if name == "cpu":
        from .cpu import CpuBackend
        return CpuBackend(threads)
    if name == "cuda":
        require(name)
        from .cuda import CudaBackend
        return CudaBackend()
    raise ValueError(f"unknown backend {name!r}; available: {', '.join(NAMES)}")


__all__ = ["Backend", "BackendUnavailable", "NAMES", "make", "require"]
