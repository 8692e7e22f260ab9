"""Execution backends: the only modules that compile and launch bodies.

``make(name, threads)`` builds the backend named by ``numerics.backend``.  Only ``"cpu"``
exists today (:mod:`lesph.backends.cpu`); :mod:`lesph.backends.cuda` holds the kernel
construction that compiles bodies for NVIDIA GPUs (used by the PTX test until the CUDA backend
lands).
"""

from __future__ import annotations

from .base import Backend

NAMES = ("cpu",)


def make(name: str = "cpu", threads: int | None = 0) -> Backend:
    """The backend ``name`` with ``threads`` worker threads (0: all cores; None: leave the
    process's setting as it is)."""
    if name == "cpu":
        from .cpu import CpuBackend
        return CpuBackend(threads)
    raise ValueError(f"unknown backend {name!r}; available: {', '.join(NAMES)}")


__all__ = ["Backend", "NAMES", "make"]
