#!/usr/bin/env bash
# lesph on one NVIDIA GPU, in one command of at most 8 minutes on an H100:
#   1. the CUDA checks on the device (tests/backends/cuda_checks.py with LESPH_CUDA_CHECKS=gpu:
#      parity with the CPU backend on the 150^2 packed Taylor-Green case, one RHS <= 1e-12 and
#      100 steps <= 1e-9; the cell sort; two runs bitwise equal; a bitwise restart);
#   2. ql_delta_les benchmarks, float64: 2D L/dx = 600 and 1200, 3D 64^3 and 128^3 (ns per
#      particle per RHS and per RK4 step, GPU memory per particle, compile time), and the CPU
#      backend on the 2D case for the GPU/CPU ratio;
#   3. decaying_turbulence at L/dx = 600, Re = 1e4, to tU/L = 2 or as far as the time allows.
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
# packed starts (150^2 and 600^2) carried in .device-cache when present, else packed here
if [ -d .device-cache/packing ] && [ -z "${LESPH_CACHE:-}" ]; then export LESPH_CACHE="$PWD/.device-cache"; fi
exec "$PYTHON" benchmarks/gpu/run.py "$OUT"
