"""A case's probes: series columns sampled at the times of the series   [docs/physics.md §11.6].

``Case.probes(params, setup)`` returns a dict of column name -> spec:

    ("pressure", point)                 Shepard-interpolated pressure at a point (Pa)
    ("velocity", point, axis)           Shepard-interpolated velocity component (m/s)
    ("extent", axis, offset)            max_f x_f[axis] + offset over the fluid (m)
    ("modes", wave vectors)             kinetic energy in Fourier modes (J; J/m in 2D)
    ("force", region, axis, part)       force on the wall particles in region (N; N/m in 2D)
    ("moment", region, axis, part, c)   its moment about c (N m; N m/m in 2D)

:func:`velocity_columns` and :func:`points_on_line` make the point probes of a line,
:func:`lesph.forces.force_columns` those of a body.  :func:`check` refuses a spec it does not
know or a point outside the box, before anything is written.
"""

from __future__ import annotations

import numpy as np

from .config import ConfigError

KINDS = ("pressure", "velocity", "extent", "modes", "force", "moment")


def points_on_line(start, end, n: int) -> np.ndarray:
    """n points evenly spaced from ``start`` to ``end`` (both included), (n, DIM)."""
    a, b = (np.asarray(v, dtype=np.float64).reshape(-1) for v in (start, end))
    if a.shape != b.shape or n < 2:
        raise ConfigError(f"points_on_line: start and end of one dimension and n >= 2, got "
                          f"{tuple(a)}, {tuple(b)}, n = {n}")
    return a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)


def velocity_columns(name: str, points, dim: int) -> dict:
    """Columns ``<name><k>_u<x>`` (k = 0, 1, ... over ``points``, (n, DIM) or one point) of the
    velocity components at each point."""
    if not name.isidentifier():
        raise ConfigError(f"velocity probe name {name!r} must be an identifier")
    pts = np.asarray(points, dtype=np.float64).reshape(-1, dim)
    return {f"{name}{k}_u{'xyz'[a]}": ("velocity", tuple(map(float, pt)), a)
            for k, pt in enumerate(pts) for a in range(dim)}


def _text(v) -> str:
    return "(" + ", ".join(f"{float(a):g}" for a in v) + ")"


def check(probes, setup) -> dict:
    """The case's probes checked: a dict of identifier-like column names -> specs of
    :data:`KINDS`, points of DIM finite numbers inside the box, axes in range; one-line
    :class:`ConfigError` otherwise."""
    if not isinstance(probes, dict):
        raise ConfigError(f"probes() must return a dict of column -> spec, got "
                          f"{type(probes).__name__}")
    d, lo, hi = setup.dim, np.array(setup.box.lo), np.array(setup.box.hi)
    for col, spec in probes.items():
        if not isinstance(spec, tuple) or not spec or spec[0] not in KINDS:
            raise ConfigError(f"probe {col!r}: a spec is a tuple whose first item is one of "
                              f"{', '.join(KINDS)}; got {spec!r}")
        kind = spec[0]
        if kind in ("pressure", "velocity"):
            try:
                pt = np.asarray(spec[1], dtype=np.float64).reshape(-1)
            except (TypeError, ValueError, IndexError):
                pt = np.array([np.nan])
            if pt.shape != (d,) or not np.isfinite(pt).all():
                raise ConfigError(f"probe {col!r}: the point must be {d} finite numbers, got "
                                  f"{spec[1:2]!r}")
            if (pt < lo).any() or (pt > hi).any():
                raise ConfigError(f"probe {col!r}: the point {_text(pt)} is outside the domain "
                                  f"{_text(lo)} .. {_text(hi)}")
        where = {"velocity": 2, "extent": 1, "force": 2, "moment": 2}.get(kind)
        if where is not None:
            axes = (2,) if (kind == "moment" and d == 2) else range(d)
            if len(spec) <= where or not isinstance(spec[where], (int, np.integer)) \
                    or spec[where] not in axes:
                raise ConfigError(f"probe {col!r}: the axis must be one of {tuple(axes)}, got "
                                  f"{spec!r}")
    return probes
