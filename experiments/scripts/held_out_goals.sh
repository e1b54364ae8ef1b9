#!/usr/bin/env bash
# The held-out-goal study (the seed's Theorem 1; experiments/held_out_goals/README.md): PointMaze-U
# trained with every goal of the G cell held out (protocol holdout) or with none held out
# (protocol corridor), both evaluated on the same five goals in the G cell. One run per protocol,
# variant and seed, one at a time, into runs/held_out_goals/<protocol>/<variant>_s<seed>; finished
# runs (final_eval.json) are skipped, interrupted ones resume.
#   experiments/scripts/held_out_goals.sh [SEEDS] [VARIANTS] [PROTOCOLS]
#   e.g. experiments/scripts/held_out_goals.sh "0" "none-raw graph-g2l32" holdout
# A variant is HIGH-LOW: HIGH is high_level (none: the flat low level; graph: the goal-graph
# planner), LOW is raw (low.bottleneck=false) or gGlC (the DGRL bottleneck, low.vq.groups=G,
# low.vq.codes=C). Everything else is configs/pointmaze_u.yaml; EXTRA adds overrides to every run.
set -euo pipefail
cd "$(dirname "$0")/../.."
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
DGRL=${DGRL:-build/bin/dgrl}
config=configs/pointmaze_u.yaml
seeds=${1:-10 11 12 13 14}
variants=${2:-none-raw none-g1l32 none-g2l32 none-g4l32 graph-raw graph-g2l32}
protocols=${3:-corridor holdout}
for p in $protocols; do
  for v in $variants; do
    [[ $v =~ ^(none|graph)-(raw|g([0-9]+)l([0-9]+))$ ]] ||
      { echo "variant '$v' is not HIGH-LOW (none|graph)-(raw|gGlC)" >&2; exit 2; }
    high=${BASH_REMATCH[1]}
    if [[ ${BASH_REMATCH[2]} == raw ]]; then
      low=(low.bottleneck=false)
    else
      low=(low.bottleneck=true low.vq.groups="${BASH_REMATCH[3]}" low.vq.codes="${BASH_REMATCH[4]}")
    fi
    for s in $seeds; do
      run=runs/held_out_goals/$p/${v}_s$s
      [[ -f $run/final_eval.json ]] && continue
      mkdir -p "${run%/*}"
      if [[ -f $run/config.yaml ]]; then
        "$DGRL" train --resume "$run" >>"$run.log" 2>&1 || echo "$run: exit $?" >&2
      else
        # shellcheck disable=SC2086
        "$DGRL" train "$config" seed="$s" env_protocol="$p" high_level="$high" "${low[@]}" \
          ${EXTRA:-} --out "$run" >>"$run.log" 2>&1 || echo "$run: exit $?" >&2
      fi
    done
  done
done
