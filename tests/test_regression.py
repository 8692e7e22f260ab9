"""Stored numbers: 20 steps of decaying_turbulence at L/dx = 40 against committed values
(tests/data/regression_decaying_turbulence.json), so that an unintended change of any kind --
a term, a constant, the packing, the time step, the integrator, the budget -- is visible.

Tolerance 1e-10 relative (of E_K for the closure residual, a difference of O(E_K) terms): far
below any change of the discretisation and far above the round-off that a reassociation of a
sum produces (1e-16 per operation; the largest drift measured after 20 steps, from packed
positions that differed in round-off, was 2e-16 E_K in the closure residual).
"""

import json

import numpy as np

from regression import DATA, run

RTOL = 1e-10


def test_twenty_steps_of_decaying_turbulence_match_the_stored_numbers(tmp_path, monkeypatch):
    monkeypatch.setenv("LESPH_CACHE", str(tmp_path))          # packs afresh: part of the check
    want = json.loads(DATA.read_text())
    got = run()
    assert got.keys() == want.keys()
    # absolute scales: the box (positions), U (velocities), E_K (energies and heats): the
    # closure residual is a difference of O(E_K) terms
    scale = {"particle": 1.0, "E_residual": want["E_K"], "Q_PST": want["E_K"]}
    bad = {k: (got[k], want[k]) for k in want
           if not np.allclose(got[k], want[k], rtol=RTOL,
                              atol=RTOL * next((v for p, v in scale.items() if k.startswith(p)),
                                               0.0))}
    assert bad == {}
