#!/usr/bin/env bash
# Learning-curve runs for the foundation issue: PointMaze-U (graph planner vs flat TD3+HER, 3 seeds,
# 100k steps) and pointmaze-large (graph vs flat, 3 seeds, 300k steps). Runs two jobs at a time (one per
# core), each pinned to one torch/OpenBLAS thread, into runs/bench/. Finished runs (with
# final_eval.json) are skipped, interrupted ones resumed, so the script can be re-run.
#   experiments/scripts/learning_runs.sh [u|large|all]
set -euo pipefail
cd "$(dirname "$0")/../.."
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
which=${1:-all}
jobs=()
if [[ $which == u || $which == all ]]; then
  for seed in 0 1 2; do
    jobs+=("configs/pointmaze_u.yaml|u_graph_s$seed|seed=$seed")
    jobs+=("configs/pointmaze_u.yaml|u_flat_s$seed|seed=$seed high_level=none low.bottleneck=false")
  done
fi
if [[ $which == large || $which == all ]]; then
  for seed in 0 1 2; do
    jobs+=("configs/pointmaze_large.yaml|large_graph_s$seed|seed=$seed")
    jobs+=("configs/pointmaze_large.yaml|large_flat_s$seed|seed=$seed high_level=none low.bottleneck=false")
  done
fi
mkdir -p runs/bench
run_one() {
  IFS='|' read -r cfg name overrides <<<"$1"
  dir=runs/bench/$name
  if [[ -f $dir/final_eval.json ]]; then echo "skip $name (done)"; return; fi
  start=$(date +%s)
  if [[ -f $dir/checkpoints/latest ]]; then
    build/bin/dgrl train --resume "$dir" >"$dir.log" 2>&1
  else
    rm -rf "$dir"
    # shellcheck disable=SC2086
    build/bin/dgrl train "$cfg" $overrides --out "$dir" >"$dir.log" 2>&1
  fi
  echo "$name done in $(( $(date +%s) - start )) s: $(grep success_rate "$dir.log" | tail -1)"
}
export -f run_one
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} bash -c 'run_one "$@"' _ {}
