"""Runs on several processes: the communicator a run reduces over, and the MPI decomposition.

``comm()`` returns the communicator of this process: :class:`SerialComm` for a plain
``lesph run``, or :class:`lesph.parallel.mpi.MpiComm` when the process was started by
``mpiexec`` (MPI's launch variables are set).  Only the modules of this package import mpi4py;
without it installed everything else works as before, and a process started by ``mpiexec``
without it stops with one line (:class:`ParallelUnavailable`).
"""

from __future__ import annotations

import os

# variables that MPI launchers set in every process they start (MPICH/Hydra, Open MPI, PMIx)
LAUNCH_VARIABLES = ("PMI_SIZE", "PMI_RANK", "OMPI_COMM_WORLD_SIZE", "PMIX_RANK")


class ParallelUnavailable(RuntimeError):
    """Started by an MPI launcher, but mpi4py cannot be imported."""


class SerialComm:
    """The communicator of a single process: every reduction is the local value."""

    rank = 0
    size = 1
    parallel = False       # no MPI: the run is not decomposed
    seconds = 0.0

    def max(self, v: float) -> float:
        return v

    def min(self, v: float) -> float:
        return v

    def any(self, flag: bool) -> bool:
        return bool(flag)

    def bcast(self, obj):
        return obj

    def barrier(self) -> None:
        pass


def launched_by_mpiexec() -> bool:
    return any(v in os.environ for v in LAUNCH_VARIABLES)


_COMM = None


def rank() -> int:
    """This process's rank: 0 without MPI; before the communicator is made, what the launcher
    says (so that an error found before MPI starts is still printed once)."""
    if _COMM is not None:
        return _COMM.rank
    for v in ("PMI_RANK", "OMPI_COMM_WORLD_RANK", "PMIX_RANK"):
        if os.environ.get(v, "").isdigit():
            return int(os.environ[v])
    return 0


def abort(code: int) -> None:
    """End every rank of the run (MPI_Abort); nothing without MPI."""
    if _COMM is not None and _COMM.parallel:
        _COMM.abort(code)


def comm():
    """This process's communicator (made once)."""
    global _COMM
    if _COMM is None:
        if launched_by_mpiexec():
            try:
                from .mpi import MpiComm
            except ImportError as e:
                raise ParallelUnavailable(
                    f"started by mpiexec, but mpi4py cannot be imported ({e}); install it with "
                    f"pip install -e '.[mpi]'") from None
            _COMM = MpiComm()
        else:
            _COMM = SerialComm()
    return _COMM
