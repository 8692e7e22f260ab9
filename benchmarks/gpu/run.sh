#!/usr/bin/env bash
# lesph on one NVIDIA GPU, in one command of at most 8 minutes on an H100 (prepare first, on the
# CPU machine: bash benchmarks/gpu/prepare.sh, and carry .device-cache):
#   0. first light: versions, and one one-line kernel compiled and launched (stops here, exit 3,
#      with one line, if that fails);
#   1. ql_delta_les benchmarks, float64: 2D L/dx = 600 and 1200, 3D 64^3 and 128^3 (ns per
#      particle per RHS and per RK4 step, GPU memory per particle, compile time);
#   2. the CUDA checks on the device (tests/backends/cuda_checks.py with LESPH_CUDA_CHECKS=gpu),
#      the most valuable first (two runs bitwise, a bitwise restart, 100 steps of ql_delta_les
#      against the CPU <= 1e-9, one RHS <= 1e-12, the cell sort, ...), cut at a time limit;
#   3. the CPU backend on the 2D case for the GPU/CPU ratio;
#   4. decaying_turbulence at L/dx = 600, Re = 1e4, to tU/L = 2 or as far as the time allows
#      (skipped without the carried 600^2 packing).
# Results: results.json and summary.md (rewritten after every part), parity.jsonl, checks.log
# and decaying_turbulence.csv in $OUT, or benchmarks/results/gpu when OUT is unset.
#
# Dry run on a machine without a GPU (tiny sizes, a few steps, the numba-cuda simulator):
#   NUMBA_ENABLE_CUDASIM=1 bash benchmarks/gpu/run.sh
# On the GPU machine: the image's python3 has numba-cuda, h5py, matplotlib, tqdm and pytest;
# lesph is imported from src/ (nothing is installed).  PYTHON=... picks another interpreter.
# LESPH_GPU_BUDGET_S (default 470) bounds the whole script's wall time.
set -uo pipefail
cd "$(dirname "$0")/../.."
if [ -z "${PYTHON:-}" ]; then
    if [ -x .venv/bin/python ]; then PYTHON=.venv/bin/python; else PYTHON=python3; fi
fi
OUT=${OUT:-benchmarks/results/gpu}
mkdir -p "$OUT"
export PYTHONPATH="$PWD/src:$PWD/tests${PYTHONPATH:+:$PYTHONPATH}" PYTHONUNBUFFERED=1
# packed starts (150^2 and 600^2) carried in .device-cache (benchmarks/gpu/prepare.sh); without
# the 600^2 one the decaying-turbulence part is skipped
if [ -d .device-cache/packing ] && [ -z "${LESPH_CACHE:-}" ]; then export LESPH_CACHE="$PWD/.device-cache"; fi
# the image has no NVVM wheel; numba-cuda then needs the system toolkit's libnvvm (nvcc 13.0 =
# the driver's CUDA 13.0, whose PTX the driver accepts) and does not infer CUDA_HOME by itself
# when it finds other CUDA wheels in site-packages
if [ -z "${CUDA_HOME:-}" ]; then
    for d in /usr/local/cuda \
             "$(command -v nvcc >/dev/null 2>&1 && dirname "$(dirname "$(readlink -f "$(command -v nvcc)")")")"; do
        # a toolkit root: an nvvm folder and a libnvvm below it (through links: -L)
        if [ -n "$d" ] && [ -d "$d/nvvm" ] && \
           [ -n "$(find -L "$d" -maxdepth 3 -name 'libnvvm.so*' -print -quit 2>/dev/null)" ]; then
            export CUDA_HOME="$d"; break
        fi
    done
fi
# numba-cuda's low-occupancy warnings (the tiny kernels of the reductions) would fill the
# returned output
export NUMBA_CUDA_LOW_OCCUPANCY_WARNINGS=0
# first light: versions, then one one-line kernel compiled and launched, within a minute; if
# that fails nothing else can run, so say why in one line and stop
timeout 120 "$PYTHON" - <<'PY' 2>&1 | tee "$OUT/first_light.log"
import os, sys
import numba
from lesph.backends import cuda as lc
from numba import cuda
print(f"python {sys.version.split()[0]}, numba {numba.__version__}, numba-cuda "
      f"{getattr(__import__('numba_cuda'), '__version__', '?')}, CUDA_HOME="
      f"{os.environ.get('CUDA_HOME', '')!r}, simulator {lc.simulator()}")
try:
    from numba.cuda.cudadrv.nvvm import NVVM
    print("NVVM", NVVM().get_version(), "driver", cuda.cudadrv.driver.driver.get_version())
except Exception as e:                     # the simulator has neither
    print(f"NVVM/driver version not read: {type(e).__name__}: {e}")
try:
    @cuda.jit
    def one(a):
        a[0] = 1.0
    a = cuda.to_device([0.0])
    one[1, 1](a)
    assert a.copy_to_host()[0] == 1.0
    print("first light: one kernel compiled, launched and read back")
except Exception as e:
    print(f"lesph: error: first kernel failed: {type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}")
    sys.exit(3)
PY
rc=${PIPESTATUS[0]}
if [ "$rc" -ne 0 ]; then
    echo "lesph: error: the first CUDA kernel did not run (exit $rc; $OUT/first_light.log); stopping" >&2
    exit 3
fi
exec "$PYTHON" benchmarks/gpu/run.py "$OUT"
