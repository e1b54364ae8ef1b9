#!/usr/bin/env bash
# Re-checks the number the README quotes for the shipped AntMaze model: `dgrl eval` on the model
# over five evaluation streams (the default one, train.eval_seed = 1000000 + its training seed 0,
# and the next four), 50 independent episodes each. Prints each stream's success and their mean,
# and exits 1 when the default stream's success differs from README.md's quoted value.
#   experiments/scripts/recheck_shipped_model.sh [path/to/dgrl]
set -euo pipefail
cd "$(dirname "$0")/../.."
DGRL=${1:-build/bin/dgrl}
model=experiments/runs/antmaze/graph_s0/model
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp -r "$model" "$tmp/model"  # dgrl eval writes its eval_*.json into the model: keep git's copy
sum=0
first=
for s in 1000000 1000001 1000002 1000003 1000004; do
  v=$("$DGRL" eval "$tmp/model" --episodes 50 --seed "$s" --json |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["success_rate"])')
  echo "evaluation seed $s: success $v"
  sum=$(python3 -c "print($sum + $v)")
  [[ -n $first ]] || first=$v
done
echo "mean over the five streams: $(python3 -c "print(round($sum / 5, 3))")"
quoted=$(sed -n 's/.*shipped model: default stream success \([0-9.]*\).*/\1/p' README.md | head -1)
if [[ -z $quoted ]]; then echo "README.md quotes no 'shipped model: default stream success X'" >&2; exit 1; fi
if python3 -c "import sys; sys.exit(0 if abs($first - $quoted) < 1e-9 else 1)"; then
  echo "README's $quoted matches"
else
  echo "README quotes $quoted; this build gives $first on the default stream" >&2
  exit 1
fi
