#!/usr/bin/env bash
# The arm-among-distractors study (src/agent/distractors_study.h): for each seed, one data set of
# 14,000 samples (`dgrl demo distractors-data`, seeded by the same seed) and the five
# representations on it (`dgrl demo distractors`), one after another at nice 10, into OUT (default
# runs/distractors). Each run's result.json, curve.csv and swap.png are kept in
# experiments/runs/distractors/<model>_s<seed>/; a finished run is skipped.
#   experiments/scripts/distractors_study.sh 10 11 12
#   MODELS='inverse inverse_dgrl' STEPS=3000 experiments/scripts/distractors_study.sh 10
set -euo pipefail
cd "$(dirname "$0")/../.."
DGRL=${DGRL:-build/bin/dgrl}
OUT=${OUT:-runs/distractors}
MODELS=${MODELS:-autoencoder autoencoder_dgrl inverse inverse_dgrl inverse_dgrl_vib}
STEPS=${STEPS:-3000}
SAMPLES=${SAMPLES:-14000}
seeds=("$@")
((${#seeds[@]} > 0)) || seeds=(10)
mkdir -p "$OUT"
for seed in "${seeds[@]}"; do
  data=$OUT/data_s$seed
  [[ -f $data/data.bin ]] || nice -n 10 "$DGRL" demo distractors-data --out "$data" --samples "$SAMPLES" --seed "$seed" --pictures 4
  for model in $MODELS; do
    run=$OUT/${model}_s$seed
    if [[ ! -f $run/result.json ]]; then
      rm -rf "$run"
      nice -n 10 "$DGRL" demo distractors --data "$data" --model "$model" --out "$run" --steps "$STEPS" --seed "$seed" >"$run.log" 2>&1
    fi
    keep=experiments/runs/distractors/${model}_s$seed
    mkdir -p "$keep"
    for f in result.json curve.csv swap.png; do
      [[ -f $run/$f ]] && cp "$run/$f" "$keep/"
    done
    echo "$("$DGRL" --version | head -1) $model seed $seed" >"$keep/build.txt"
    echo "kept $keep"
  done
done
