"""The stored-number regression case: 20 steps of ``decaying_turbulence`` at L/dx = 40 (the
seed's 8 x 8 Taylor-Green array on packed particles, Re = 1e4, ql_delta_les, budget on).

``python tests/regression.py`` rewrites tests/data/regression_decaying_turbulence.json (do so
only for an intended change of the results, and say why in the commit message).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

DATA = Path(__file__).parent / "data" / "regression_decaying_turbulence.json"
STEPS = 20
SERIES = ("t", "dt", "E_K", "E_C", "enstrophy", "u_max", "rho_min", "rho_max", "Q_nu", "Q_T",
          "Q_delta", "Q_PST", "E_residual")
PROBES = (0, 537, 1111, 1599)          # particle ids whose state is stored


def run() -> dict:
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation
    sim = Simulation(resolve({"case": "decaying_turbulence",
                              "decaying_turbulence": {"L_dx": 40},
                              "time": {"max_steps": STEPS}, "numerics": {"threads": 1}}))
    sim.initialise()
    sim.run(progress=False)
    row = dict(zip(sim.series_columns(), sim.series[-1]))
    st = sim.state
    by_id = np.argsort(st.id)
    out = {"steps": sim.step_count, **{k: float(row[k]) for k in SERIES},
           "sum_x": float(st.x.sum()), "sum_u2": float((st.u * st.u).sum()),
           "sum_rho": float(st.rho.sum())}
    for i in PROBES:
        k = by_id[i]
        out[f"particle_{i}"] = [*map(float, st.x[:, k]), *map(float, st.u[:, k]), float(st.rho[k])]
    return out


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    DATA.write_text(json.dumps(run(), indent=1) + "\n")
    print(f"wrote {DATA}")
