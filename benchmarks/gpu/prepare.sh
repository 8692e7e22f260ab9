#!/usr/bin/env bash
# Run on the CPU machine before a GPU call: builds what benchmarks/gpu/run.sh needs and would
# otherwise make on the GPU machine's time, into .device-cache/ (git-ignored), which the call
# then carries (the run tool's carry: [".device-cache"]):
#   .device-cache/packing/  the packed starts of 150^2 (the checks' Taylor-Green case) and 600^2
#                           (the decaying-turbulence part), about 12 s and 13 min on 2 cores.
# The GPU image has numba, numba-cuda and the CUDA 13.0 toolkit (whose libnvvm run.sh uses
# through CUDA_HOME), h5py, matplotlib, tqdm and pytest: run.sh installs nothing.
#
#     bash benchmarks/gpu/prepare.sh          # venv active or .venv present
set -euo pipefail
cd "$(dirname "$0")/../.."
PYTHON=${PYTHON:-$([ -x .venv/bin/python ] && echo .venv/bin/python || echo python3)}
mkdir -p .device-cache
export LESPH_CACHE="$PWD/.device-cache"
t0=$(date +%s)
"$PYTHON" - <<'PY'
import time
from lesph.packing import cache_path, packed_positions
for n in (150, 600):
    t = time.perf_counter()
    had = cache_path(n).exists()
    packed_positions(n)
    print(f"packing {n}^2: {'cached' if had else 'made'} in {time.perf_counter() - t:.0f} s "
          f"-> {cache_path(n)}", flush=True)
PY
echo "prepare.sh: done in $(( $(date +%s) - t0 )) s; carry .device-cache with the tree"
