"""Crash-safe output of lesph, one format a module:

* :mod:`lesph.io.atomic`     -- :func:`atomic_write` and friends (every writer uses them)
* :mod:`lesph.io.vtk`        -- :func:`write_vtp`, :func:`write_pvtp`, :func:`read_vtp`,
  :class:`PVDIndex` (ParaView)
* :mod:`lesph.io.checkpoint` -- :func:`write_checkpoint`, :func:`read_checkpoint`,
  :class:`CheckpointError` (HDF5)
* :mod:`lesph.io.tables`     -- :func:`write_csv`, :func:`read_csv`
"""

from .atomic import atomic_write, atomic_write_bytes, atomic_write_text
from .checkpoint import CheckpointError, read_checkpoint, write_checkpoint
from .tables import read_csv, write_csv
from .vtk import PVDIndex, read_vtp, write_pvtp, write_vtp

__all__ = [
    "CheckpointError",
    "PVDIndex",
    "atomic_write",
    "atomic_write_bytes",
    "atomic_write_text",
    "read_checkpoint",
    "read_csv",
    "read_vtp",
    "write_checkpoint",
    "write_csv",
    "write_pvtp",
    "write_vtp",
]
