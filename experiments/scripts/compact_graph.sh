#!/usr/bin/env bash
# The compact-abstraction study (experiments/compact_graph/README.md): the graph planner on a task
# with fewer or coarser codes, one run per variant and seed, trained one at a time into
# runs/compact_graph/<task>/<variant>_s<seed> (finished runs, with final_eval.json, are skipped).
#   experiments/scripts/compact_graph.sh [CONFIG] [SEEDS] [VARIANTS]
#   e.g. experiments/scripts/compact_graph.sh configs/pointmaze_u.yaml "0" "g2l32 g1l16"
# A variant gGlC is low.vq.groups=G low.vq.codes=C; EXTRA adds overrides to every run and TAG
# to its name (e.g. EXTRA=low.bottleneck=false TAG=_raw: the low level sees raw goals).
set -euo pipefail
cd "$(dirname "$0")/../.."
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
DGRL=${DGRL:-build/bin/dgrl}
config=${1:-configs/pointmaze_u.yaml}
seeds=${2:-0}
variants=${3:-g2l32 g1l32 g1l16 g1l8 g2l4}
task=$(sed -n 's/^env: *//p' "$config" | head -1)
for v in $variants; do
  [[ $v =~ ^g([0-9]+)l([0-9]+)$ ]] || { echo "variant '$v' is not gGlC" >&2; exit 2; }
  g=${BASH_REMATCH[1]} c=${BASH_REMATCH[2]}
  for s in $seeds; do
    run=runs/compact_graph/$task/${v}${TAG:-}_s$s
    [[ -f $run/final_eval.json ]] && continue
    mkdir -p "${run%/*}"
    if [[ -f $run/config.yaml ]]; then
      "$DGRL" train --resume "$run" >>"$run.log" 2>&1 || echo "$run: exit $?" >&2
    else
      # shellcheck disable=SC2086
      "$DGRL" train "$config" seed="$s" low.vq.groups="$g" low.vq.codes="$c" ${EXTRA:-} \
        --out "$run" >>"$run.log" 2>&1 || echo "$run: exit $?" >&2
    fi
  done
done
