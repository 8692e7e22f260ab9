"""Reading a run directory's results back: its parameters, time series, snapshots and last
checkpoint, for reports, validation scripts and users' own analysis (the one reader; the run
directory's writer is :mod:`lesph.rundir`).

    from lesph.results import Results
    r = Results("runs/tc40")
    r.series["inner_Mz"][-1]                      # a column of timeseries.csv (numpy array)
    for t, points, fields in r.snapshots():       # every snapshot, in time order
        u = fields["velocity"]                    # (3, n), as ParaView reads it
    state = r.checkpoint()                        # arrays of the last checkpoint, by id order
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import io
from .config import load_toml


def columns(cols, rows) -> dict[str, np.ndarray]:
    """CSV rows (:func:`lesph.io.read_csv`) as columns: float arrays, string arrays for the
    non-numeric ones (dt_limit)."""
    out = {}
    for k, c in enumerate(cols):
        v = [r[k] for r in rows]
        out[c] = np.array(v, dtype=float if all(isinstance(x, float) for x in v) else str)
    return out


class ResultsError(RuntimeError):
    """A run directory lacks what was asked of it (one line naming the file)."""


class Results:
    """The results of the run directory ``d``: ``params`` (params.toml, resolved), ``series``
    (timeseries.csv by column: float arrays, ``dt_limit`` strings) and ``times`` (of the
    snapshots in particles.pvd)."""

    def __init__(self, d):
        self.dir = Path(d)
        p = self.dir / "params.toml"
        if not p.is_file():
            raise ResultsError(f"{self.dir}: no params.toml (not a lesph run directory, or not "
                               f"started)")
        self.params = load_toml(p)
        self._series = None

    @property
    def case(self) -> str:
        return self.params["case"]

    @property
    def case_params(self) -> dict:
        return self.params.get(self.case, {})

    @property
    def series(self) -> dict[str, np.ndarray]:
        if self._series is None:
            path = self.dir / "timeseries.csv"
            try:
                cols, rows = io.read_csv(path)
            except (OSError, ValueError) as e:
                raise ResultsError(f"{path}: {e}") from None
            self._series = columns(cols, rows)
        return self._series

    def _entries(self) -> list[tuple[float, str]]:
        pvd = self.dir / "particles.pvd"
        return list(io.PVDIndex(pvd).entries) if pvd.is_file() else []

    @property
    def times(self) -> list[float]:
        return [t for t, _ in self._entries()]

    def snapshots(self):
        """(t, points (3, n), fields by name) of every snapshot, in time order."""
        for t, rel in self._entries():
            pts, fields = io.read_vtp(self.dir / rel)
            yield t, pts, fields

    def snapshot(self, k: int = -1):
        """(t, points, fields) of the k-th snapshot (default: the last)."""
        entries = self._entries()
        if not entries:
            raise ResultsError(f"{self.dir}: no snapshots in particles.pvd")
        t, rel = entries[k]
        pts, fields = io.read_vtp(self.dir / rel)
        return t, pts, fields

    def checkpoint(self, order_by_id: bool = True) -> dict[str, np.ndarray]:
        """The arrays of the last checkpoint, particles in id order (``order_by_id``)."""
        cks = sorted((self.dir / "checkpoints").glob("ckpt_*.h5"))
        if not cks:
            raise ResultsError(f"{self.dir}: no checkpoint in {self.dir / 'checkpoints'}")
        arrays = io.read_checkpoint(cks[-1])[0]
        if not order_by_id or "id" not in arrays:
            return arrays
        o = np.argsort(arrays["id"])
        n = arrays["id"].shape[0]
        return {k: (v[..., o] if v.shape and v.shape[-1] == n else v) for k, v in arrays.items()}
