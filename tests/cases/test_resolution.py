"""The resolution warnings of the cases: one line below each case's bound, none at it."""

import warnings

import pytest

from lesph.cases import resolution
from lesph.runconfig import resolve


def warned(raw: dict) -> list[str]:
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        resolve(raw)
    return [str(x.message) for x in w]


@pytest.mark.parametrize("case, key, coarse, fine", [
    ("decaying_turbulence", "L_dx", 32, 8 * resolution.PER_VORTEX),
    ("taylor_green", "L_dx", 20, 2 * resolution.PER_VORTEX),
    ("taylor_green_3d", "L_dx", 24, 2 * resolution.PER_VORTEX),
    ("poiseuille", "H_dx", resolution.ACROSS - 1, resolution.ACROSS),
    ("duct", "H_dx", 8, resolution.ACROSS),
    ("lid_driven_cavity", "L_dx", 9, resolution.ACROSS),
    ("dam_break", "H_dx", 18, 20),           # the column is H/2 wide: 9 and 10 particles
    ("hydrostatic_tank", "H_dx", 9, resolution.ACROSS),
])
def test_one_warning_below_the_bound_none_at_it(case, key, coarse, fine):
    w = warned({"case": case, case: {key: coarse}})
    assert len(w) == 1 and (f"{case}.{key}" in w[0] or f"raise {case}.{key}" in w[0]), w
    assert warned({"case": case, case: {key: fine}}) == []


def test_the_decaying_array_names_particles_per_vortex_cell():
    w = warned({"case": "decaying_turbulence", "decaying_turbulence": {"L_dx": 32}})
    assert "4 particles per vortex cell" in w[0] and ">= 128" in w[0]


def test_a_length_rounded_to_whole_particles_is_named():
    """dam_break at H/dx = 25: the column's 0.5 H is 12.5 particles, built as 12 (0.48 H); the
    tank's 2.5 H and 1.5 H likewise; a whole count says nothing."""
    w = warned({"case": "dam_break", "dam_break": {"H_dx": 25}})
    assert any("dam_break.width = 0.5" in m and "rounded to 12 particles (0.48)" in m
               for m in w), w
    assert sum("rounded" in m for m in w) == 3
    assert resolution.whole("x", "k", 0.5, 40) == 20
