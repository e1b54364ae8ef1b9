#!/usr/bin/env bash
# The graph planner with SGM pruning on a finished run's low level, with planner.reach_radius 0 (a
# path node is reached only by its code) and 0.5 (also within 0.5 of its prototype), under both
# of antmaze's protocols, 50 episodes each (experiments/reach_radius/reach_radius.md). Works on a copy of the
# run's latest checkpoint in /tmp/rr/TAG, so the run directory is left as it is.
#   DGRL=runs/bin/dgrl-6559446 experiments/scripts/reach_radius_evals.sh runs/antmaze/dgrl_hrac_s0 dgrl_hrac_s0
set -euo pipefail
cd "$(dirname "$0")/../.."
(( $# == 2 )) || { sed -n '2,6p' "$0"; exit 2; }
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
bin=${DGRL:-build/bin/dgrl}
src=${1%/} tag=$2 d=/tmp/rr/$2
mkdir -p "$d/checkpoints"
cp "$src/config.yaml" "$src/history.json" "$src/metrics.csv" "$d/"
latest=$(cat "$src/checkpoints/latest")
cp "$src/checkpoints/$latest" "$d/checkpoints/"
echo "$latest" >"$d/checkpoints/latest"
for rr in 0 0.5; do
  for p in hrac dhrl; do
    r=$("$bin" eval "$d" --high-level graph planner.prune_after=1 planner.reach_radius=$rr \
      --protocol $p --episodes 50 2>&1 | sed -n 2p)
    echo "$tag reach_radius=$rr $p: $r"
  done
done
