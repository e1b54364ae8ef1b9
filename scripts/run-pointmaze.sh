#!/usr/bin/env bash
# The main job: installs what is missing, builds, trains DGRL (graph planner over the quantized
# goal codes) on PointMaze-U with the default config, evaluates it, and prints the success rate
# and the run directory. Extra arguments are config overrides, e.g. seed=1 high_level=none.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
run_dir=${RUN_DIR:-runs/pointmaze_u-$(date +%Y%m%d-%H%M%S)}
build/bin/dgrl train configs/pointmaze_u.yaml "$@" --out "$run_dir"
build/bin/dgrl eval "$run_dir" --episodes 50
echo "run directory: $run_dir"
