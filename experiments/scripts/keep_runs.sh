#!/usr/bin/env bash
# Copies the small records of each run under runs/<task>/ (config.yaml, metrics.csv, history.json,
# final_eval.json, eval_*.json: what `dgrl compare` and `dgrl plot` read, and final_evals.txt:
# the end poses and goal-code stats of final_evals.sh, ~40 KB a run) into
# experiments/runs/<task>/<name>/, so the results outlive the machine: runs/ is not in git, and
# a new machine starts without it (2026-12-15 lost two half-trained runs that way). Checkpoints,
# graphs and TensorBoard files stay in runs/. A kept record is a valid RUN_DIR for compare/plot;
# hierarchy_report.sh uses it for runs that runs/ no longer has. A record's model/ (the run's
# `dgrl export`, a few MB: kept only for the runs chosen, with MODEL=) is left in place.
#   experiments/scripts/keep_runs.sh antpush antfall      # or no task: every task under runs/
#   MODEL='antmaze/graph_s0' experiments/scripts/keep_runs.sh antmaze   # also export that finished
#                                                   # run's model into its record's model/
set -euo pipefail
cd "$(dirname "$0")/../.."
tasks=("$@")
if ((${#tasks[@]} == 0)); then
  mapfile -t tasks < <(find runs -mindepth 1 -maxdepth 1 -type d ! -name bin -printf '%f\n' | sort)
fi
for task in "${tasks[@]}"; do
  [[ -d runs/$task ]] || { echo "keep_runs: no runs/$task" >&2; exit 2; }
  for d in runs/"$task"/*/; do
    d=${d%/}
    [[ -f $d/config.yaml && -f $d/metrics.csv ]] || continue
    keep=experiments/runs/$task/$(basename "$d")
    mkdir -p "$keep.tmp"
    for f in "$d"/config.yaml "$d"/metrics.csv "$d"/history.json "$d"/final_eval.json "$d"/final_evals.txt \
      "$d"/eval_*.json; do
      [[ -f $f ]] && cp "$f" "$keep.tmp/"
    done
    [[ -d $keep/model ]] && mv "$keep/model" "$keep.tmp/model"
    if [[ -n ${MODEL:-} && ! -d $keep.tmp/model && -f $d/final_eval.json ]] &&
      echo "$task/$(basename "$d")" | grep -Eq -- "$MODEL"; then
      ${DGRL:-build/bin/dgrl} export "$d" --out "$keep.tmp/model" >/dev/null
    fi
    rm -rf "$keep" && mv "$keep.tmp" "$keep"  # whole records only
    echo "kept $keep ($(du -sk "$keep" | cut -f1) KB)"
  done
done
