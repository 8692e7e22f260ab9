"""Settings for every test process (the xdist workers and the children they start)."""

import os

# The workers (one per core) each run Numba's OpenMP kernels on every core, so the machine has
# twice as many threads as cores; libgomp's idle threads spin by default, taking the core from
# the other worker's busy ones.  Passive waiting changes no result, only who gets the core.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
