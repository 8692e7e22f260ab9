#!/usr/bin/env bash
# A/B of the speed table of issue 32: `lesph bench` of an earlier tree (OLD, e.g. a
# `git worktree add ../base 16cf9fe`) and of this one, in interleaved rounds (old, new, old,
# new, ...) in one command, so that both sides see the same machine and load.  2D at
# N = 360 000 (L/dx = 600) for every scheme, 3D ql_delta_les at 64^3, each on 1 and 2 threads.
# Raw JSON in benchmarks/results/speed_ab/ (or $SPEED_AB_OUT), the table by
# benchmarks/speed_ab_table.py.
#
#     bash benchmarks/speed_ab.sh ../base [ROUNDS]     # venv active; ~14 min a round
set -euo pipefail
cd "$(dirname "$0")/.."
OLD=$(cd "${1:?usage: bash benchmarks/speed_ab.sh OLD_TREE [ROUNDS]}" && pwd)
ROUNDS=${2:-2}
FIRST=${SPEED_AB_FIRST:-1}      # number of the first round (to add rounds to a folder)
R=${SPEED_AB_OUT:-benchmarks/results/speed_ab}
mkdir -p "$R"
uptime
for k in $(seq "$FIRST" $((FIRST + ROUNDS - 1))); do
  for side in old new; do
    src=$([ "$side" = old ] && echo "$OLD/src" || echo "$PWD/src")
    PYTHONPATH=$src lesph bench --scheme ql_delta_les,delta_sph,delta_les,sps --sizes 600 \
      --threads 1,2 --repeats 3 --json "$R/${side}_2d_$k.json"
    PYTHONPATH=$src lesph bench --dim 3 --scheme ql_delta_les --sizes 64 --threads 1,2 \
      --repeats 1 --json "$R/${side}_3d_$k.json"
  done
done
uptime
python benchmarks/speed_ab_table.py "$R"
