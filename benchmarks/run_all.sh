#!/usr/bin/env bash
# Every measurement quoted in benchmarks/README.md and docs/performance.md, in one go, on an
# otherwise idle machine (each command prints the load average it saw).  About 25 minutes on
# the project's 2-core machine.  Results go to benchmarks/results/ (JSON, and PNG plots).
#
#     bash benchmarks/run_all.sh            # from the repository root, venv active
set -euo pipefail
cd "$(dirname "$0")/.."
R=benchmarks/results
mkdir -p "$R"
uptime

# the machine's ceilings (roofline)
python benchmarks/machine.py --json "$R/machine.json"

# ql_delta_les 2D: cost per particle from 1e4 to 1e6 particles, 1 and 2 threads (three runs)
for k in 1 2 3; do
  lesph bench --scheme ql_delta_les --sizes 100,150,300,600,1000 --threads 1,2 --repeats 3 \
    --json "$R/bench_ql_delta_les_2d_$k.json"
done

# the other schemes, 2D
lesph bench --scheme delta_les,sps,delta_sph --sizes 100,300,1000 --threads 1,2 --repeats 3 \
  --json "$R/bench_other_schemes_2d.json"

# ql_delta_les 3D: 1e5 to 1e6 particles
lesph bench --dim 3 --scheme ql_delta_les --sizes 47,64,100 --threads 1,2 --repeats 1 \
  --json "$R/bench_ql_delta_les_3d.json"

# neighbour-table policy
python benchmarks/skin.py --scheme ql_delta_les --json "$R/skin_ql_delta_les.json"

# PySPH side by side (installs PySPH into benchmarks/out/pysph-venv on first use)
python benchmarks/pysph_side_by_side.py --nx 300 --json "$R/pysph_side_by_side.json"

# start-up with a warm Numba cache: the second run of the default case
python benchmarks/startup.py --json "$R/startup.json"
uptime
