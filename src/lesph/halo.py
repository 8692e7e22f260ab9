"""The halo: copies of other processes' particles that a process's gathers read.

A pass that gathers over neighbours reads some per-particle fields at neighbours j (its
``reads``, :class:`lesph.schemes.stages.Pass`); with a domain decomposition, the neighbours
near a block face belong to another process, and those fields must be refreshed in the halo
before the pass.  The stage driver calls :meth:`Halo.refresh` before every gather with the
names it reads.

In a single process every neighbour is local: the halo is empty and there is nothing to
refresh.  A domain decomposition implements the same method (exchange of the named fields with
the neighbouring blocks).
"""

from __future__ import annotations


class Halo:
    """The halo of a single process: empty."""

    def refresh(self, names: tuple[str, ...], fields: dict) -> None:
        """Bring ``fields[name]`` of the halo particles up to date for every name in ``names``
        (nothing to do without other processes)."""
