#!/usr/bin/env bash
# Trains the KeyChest agents (configs/keychest_<agent>.yaml; AGENTS, by default HRAC and DGRL+HRAC
# with HRAC's A2C controller, the same two over the DQN low level, and the graph planner) for the given
# seeds, one after another at nice 19, into OUT (default runs/keychest), and keeps each run's small
# records (config.yaml, metrics.csv, history.json, final_eval.json) in
# experiments/runs/keychest/<agent>_s<seed>/. Extra config overrides go in OVERRIDES, e.g.
#   OVERRIDES='total_steps=100000 train.warmup_steps=20000 hrac.adj_interval=20000' \
#     experiments/scripts/keychest_runs.sh 0 1 2
set -euo pipefail
cd "$(dirname "$0")/../.."
DGRL=${DGRL:-build/bin/dgrl}
OUT=${OUT:-runs/keychest}
AGENTS=${AGENTS:-hrac dgrl_hrac hrac_dqn dgrl_hrac_dqn graph}
seeds=("$@")
((${#seeds[@]} > 0)) || seeds=(0)
read -r -a extra <<<"${OVERRIDES:-}"
mkdir -p "$OUT"
for seed in "${seeds[@]}"; do
  for agent in $AGENTS; do
    run=$OUT/${agent}_s$seed
    if [[ -f $run/final_eval.json ]]; then
      echo "keychest_runs: $run is done"
    elif [[ -f $run/config.yaml ]]; then
      nice -n 19 "$DGRL" train --resume "$run"
    else
      nice -n 19 "$DGRL" train "configs/keychest_$agent.yaml" "seed=$seed" "${extra[@]}" --out "$run"
    fi
    keep=experiments/runs/keychest/${agent}_s$seed
    mkdir -p "$keep"
    for f in config.yaml metrics.csv history.json final_eval.json; do
      [[ -f $run/$f ]] && cp "$run/$f" "$keep/"
    done
    echo "kept $keep"
  done
done
