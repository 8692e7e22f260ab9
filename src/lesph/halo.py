"""The halo and the owned particles: what a process computes, what it copies from other
processes, and the global reductions over the particles it owns.

A process's particle arrays hold the particles it owns first (indices 0 .. owned-1) and then
its halo: copies of other processes' particles that its gathers read at neighbours j.  Bodies
run over the owned particles only; a pass that gathers reads some per-particle fields at j (its
``reads``, :class:`lesph.schemes.stages.Pass`), which must be refreshed in the halo before it:
the stage driver calls :meth:`Halo.refresh` with the names it reads.  Reductions over particles
(dt limits, the health check, energies, budget powers) cover the owned particles of every
process: :meth:`Halo.sum`, :meth:`Halo.max`, :meth:`Halo.min`, :meth:`Halo.max_norm`.

:class:`Halo` is the single process's: everything is owned, the halo is empty and the
reductions are the backend's.  The MPI decomposition (:mod:`lesph.parallel.decomposition`)
implements the same methods.
"""

from __future__ import annotations


class Halo:
    """The halo of a single process: empty; every particle is owned."""

    def __init__(self, backend=None):
        self.backend = backend

    def owned(self, n: int) -> int:
        """How many of the n particles in the arrays this process owns (and computes)."""
        return n

    def refresh(self, names: tuple[str, ...], fields: dict) -> None:
        """Bring ``fields[name]`` of the halo particles up to date for every name in ``names``
        (nothing to do without other processes)."""

    def sum(self, a, axis=None):
        """Sum over the particles of ``a`` (``axis``: its particle axis; None for (n,)), in an
        order that does not depend on how the particles are stored or split."""
        return self.backend.sum(a, axis=axis)

    def max(self, a) -> float:
        return self.backend.max(a)

    def min(self, a) -> float:
        return self.backend.min(a)

    def max_norm(self, v) -> float:
        return self.backend.max_norm(v)

    def pick(self, candidate):
        """The one of every process's ``candidate`` (a tuple, None for none) that sorts first
        (of one process: its own)."""
        return candidate
