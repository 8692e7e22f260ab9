"""What a report reads: run directories (params.toml, timeseries.csv, the snapshots) and the
spectral-reference series, with the MLS gridding of snapshot fields."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import io
from ..config import load_toml
from ..domain import Box
from ..kernels import kernel_radius, smoothing_length
from ..mls import fill_holes, mls_to_grid
from ..results import columns
from ..schemes import REPORT_ORDER, SCHEMES
from .metrics import transition_time


class ReportError(RuntimeError):
    """A run directory cannot be reported on (missing files, wrong case)."""


def label(name: str) -> str:
    """The name in figures of a scheme, or of a run's :attr:`Run.name` (the scheme's label,
    then its keys off their defaults)."""
    scheme, sep, rest = name.partition(" (")
    return (SCHEMES[scheme].label if scheme in SCHEMES else scheme) + sep + rest


def variant(params: dict) -> str:
    """The run's scheme keys that differ from the scheme's defaults, 'key=value, ...' (''
    for none): what tells apart the runs of a study's --vary."""
    scheme = params["scheme"]
    spec = SCHEMES[scheme].PARAMS if scheme in SCHEMES else {}
    own = params.get(scheme, {})
    return ", ".join(f"{k}={own[k]}" for k in spec if k in own and own[k] != spec[k].default)


@dataclass(eq=False)
class Run:
    """A finished (or partial) decaying-turbulence run directory; ``params`` are the resolved
    parameters of its params.toml (every key present)."""

    dir: Path
    params: dict
    series: dict = field(repr=False)
    snapshots: list = field(repr=False)         # (t, relative path) of the .pvd index

    def __post_init__(self):
        case = self.params[self.params["case"]]
        self.scheme = self.params["scheme"]
        # the scheme, with its keys off their defaults: a run's name in tables and figures
        self.variant = variant(self.params)
        self.name = self.scheme + (f" ({self.variant})" if self.variant else "")
        self.Re, self.L_dx, self.seed = float(case["Re"]), int(case["L_dx"]), int(case["seed"])
        self.L, self.U, self.rho0 = float(case["L"]), float(case["U"]), float(case["rho0"])
        self.R = kernel_radius(smoothing_length(self.L / self.L_dx))
        self.label = f"{label(self.name)}, Re {self.Re:.0e}, L/Δx {self.L_dx}"
        self._grid_cache = {}

    def velocity_grid(self, t: float):
        """(gridded velocity at t with MLS holes filled, number of holes), or (None, 0): the
        spectra need a complete grid (:func:`lesph.mls.fill_holes`)."""
        ug = self.grid(t, "velocity")
        return (None, 0) if ug is None else fill_holes(ug)

    def times(self) -> list[float]:
        return [t for t, _ in self.snapshots]

    def snapshot(self, t: float):
        for time, rel in self.snapshots:
            if abs(time - t) < 1e-9 * max(1.0, abs(t)):
                return io.read_vtp(self.dir / rel)
        return None

    def grid(self, t: float, name: str):
        """Field ``name`` of the snapshot at t on the L_dx^2 periodic grid (MLS, radius R);
        vectors as (2, N_g, N_g).  None when there is no snapshot at t."""
        key = (round(t, 9), name)
        if key not in self._grid_cache:
            snap = self.snapshot(t)
            if snap is None:
                return None
            x, f = snap
            v = f[name][:2] if f[name].ndim == 2 else f[name]
            box = Box((0.0, 0.0), (self.L, self.L), (True, True))
            self._grid_cache[key] = mls_to_grid(x[:2], f["V"], v, box, self.L_dx, self.R)
        return self._grid_cache[key]


def read_columns(path) -> dict[str, np.ndarray]:
    """Columns of a CSV written by lesph or the validation scripts (:func:`lesph.io.read_csv`):
    float arrays, and string arrays for non-numeric columns (dt_limit)."""
    try:
        cols, rows = io.read_csv(path)
    except (OSError, ValueError) as e:
        raise ReportError(str(e)) from None
    if not rows:
        raise ReportError(f"{path} has no rows")
    return columns(cols, rows)


def read_series(path: Path) -> dict[str, np.ndarray]:
    """A run's timeseries.csv as columns; dt_limit (binding limit names) stays strings."""
    out = read_columns(path)
    if "dt_limit" in out:
        out["dt_limit"] = out["dt_limit"].astype(str)
    return out


def load_run(d) -> Run:
    d = Path(d)
    for f in ("params.toml", "timeseries.csv", "particles.pvd"):
        if not (d / f).is_file():
            raise ReportError(f"{d}: no {f} (not a lesph run directory, or not started)")
    params = load_toml(d / "params.toml")
    if params.get("case") != "decaying_turbulence":
        raise ReportError(f"{d}: case {params.get('case')!r}; reports are for "
                          f"decaying_turbulence runs")
    return Run(d, params, read_series(d / "timeseries.csv"),
               list(io.PVDIndex(d / "particles.pvd").entries))


def sorted_runs(runs):
    """By Re, resolution, scheme (in the schemes' report order), variant, seed."""
    return sorted(runs, key=lambda r: (r.Re, r.L_dx, REPORT_ORDER.index(r.scheme)
                                       if r.scheme in REPORT_ORDER else 9, r.variant, r.seed))


def read_reference(path) -> dict:
    """A spectral-reference series (validation/spectral/run.py *_series.csv), with its spectra
    file beside it if present."""
    path = Path(path)
    ref = read_columns(path)
    ref["name"] = path.name.replace("_series.csv", "")
    for part in ref["name"].split("_"):
        if part.startswith("Re"):
            ref["Re"] = float(part[2:])
    sp = path.with_name(path.name.replace("_series.csv", "_spectra.csv"))
    if sp.exists():
        ref["spectra"] = read_columns(sp)
    ref["t_tr"] = transition_time(ref["t"], ref["outside_tg"])
    return ref
