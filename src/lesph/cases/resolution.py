"""The coarsest resolutions the cases are meant for, and the warnings below them
[docs/usage.md "Resolution"].

A run below these bounds is allowed (a quick look, a test) but says so in one line: its result
is dominated by the discretisation, not by the flow.  The bounds count particles against the
kernel radius R = 4 dx (Wendland C2, h = 2 dx):

* a **vortex cell** (side L/n of a Taylor-Green array) of fewer than :data:`PER_VORTEX` = 16
  particles, four kernel radii: the vortex is not much wider than the kernel, and the schemes'
  own dissipation takes most of its energy within half a turnover (validation/taylor_green/
  resolution.md);
* a flow **between walls** (a channel's or duct's height, a cavity's side, a column's or tank's
  smaller side) of fewer than :data:`ACROSS` = 10 particles, two and a half kernel radii: at
  most two rows of particles have a kernel support free of the walls.

Parameters that are rounded to a whole number of particles are also named when the rounding
changes them.
"""

from __future__ import annotations

import warnings

PER_VORTEX = 16
ACROSS = 10


def vortex_cells(name: str, key: str, L_dx: int, cells: int) -> None:
    """Warn when a vortex cell of the n x n array, L/dx / n particles wide, is under
    :data:`PER_VORTEX` particles."""
    per = L_dx / cells
    if per < PER_VORTEX:
        warnings.warn(f"{name}.{key} = {L_dx} gives {per:g} particles per vortex cell (fewer "
                      f"than {PER_VORTEX}, four kernel radii): the schemes' dissipation, not the "
                      f"flow's, will dominate; use {name}.{key} >= {PER_VORTEX * cells}",
                      stacklevel=3)


def across(name: str, what: str, n: float, hint: str) -> None:
    """Warn when ``what`` holds fewer than :data:`ACROSS` particles (``n``); ``hint``: the
    parameter to raise."""
    if n < ACROSS:
        warnings.warn(f"{name}: {what} is {n:g} particles across (fewer than {ACROSS}, 2.5 "
                      f"kernel radii): at most two rows have a kernel support free of the walls; raise {hint}",
                      stacklevel=3)


def whole(name: str, key: str, value: float, n: int) -> int:
    """``value`` x ``n`` rounded to a whole number of particles (at least 1), as the case's
    geometry rounds it, with a warning naming ``key`` when that changes it (a case's check
    calls it; its geometry rounds silently, being called many times)."""
    k = max(1, round(value * n))
    if abs(k - value * n) > 1e-9 * max(1.0, value * n):
        warnings.warn(f"{name}.{key} = {value:g} is {value * n:g} particles at this resolution; "
                      f"rounded to {k} particles ({k / n:g})", stacklevel=3)
    return k
