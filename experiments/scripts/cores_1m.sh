#!/usr/bin/env bash
# One 1M-step AntMaze graph-planner run (configs/antmaze_graph_g8.yaml) on one core and on two
# (train.threads=1, then 2), one after the other on an otherwise idle machine, with one binary and
# one OpenBLAS kernel set. Writes runs/cores/<name> and prints each run's wall clock and where it
# went; experiments/cores_1m/README.md is the write-up.
#   DGRL=runs/bin/dgrl-X [TAG=_name] experiments/scripts/cores_1m.sh [SEED] [THREADS...]
# PAUSE="PID ..." stops those processes while it runs (kill -STOP) and continues them after.
set -euo pipefail
cd "$(dirname "$0")/../.."
dgrl=${DGRL:-build/bin/dgrl}
seed=${1:-10}
shift || true
threads=("$@")
[[ ${#threads[@]} -eq 0 ]] && threads=(1 2)
[[ -n ${PAUSE:-} ]] && kill -STOP $PAUSE && trap 'kill -CONT $PAUSE' EXIT
core=${OPENBLAS_CORETYPE:-}
[[ -z $core || $core == Haswell ]] && core=$(env -u OPENBLAS_CORETYPE "$dgrl" bench blas --best)
export OPENBLAS_CORETYPE=$core
mkdir -p runs/cores
for t in "${threads[@]}"; do
  run=runs/cores/threads${t}${TAG:-}_s$seed
  echo "$(date -u +%FT%TZ) $run: $("$dgrl" --version) OPENBLAS_CORETYPE=$core load $(cut -d' ' -f1-3 /proc/loadavg)"
  if [[ -f $run/final_eval.json ]]; then
    echo "$run: finished already"
  elif [[ -d $run ]]; then
    "$dgrl" train --resume "$run" >"$run.log" 2>&1
  else
    "$dgrl" train configs/antmaze_graph_g8.yaml "seed=$seed" "train.threads=$t" --out "$run" >"$run.log" 2>&1
  fi
  echo "$(date -u +%FT%TZ) $run: done, load $(cut -d' ' -f1-3 /proc/loadavg)"
  python3 - "$run/metrics.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
r = rows[-1]
tot = float(r["time/elapsed_s"])
parts = ["env", "update", "plan", "graph", "eval"]
print(f"  steps {r['step']}  wall {tot:.0f} s ({tot / 60:.1f} min)  eval success {r['eval/success_rate']}  " +
      "  ".join(f"{p} {float(r['time/' + p + '_s']):.0f} s" for p in parts))
PY
done
