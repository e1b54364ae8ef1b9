#!/usr/bin/env bash
# The hierarchical-agent runs of issue 4, resumable across sessions: each job trains into
# runs/<task>/<agent>_s<seed> (a fresh run, or `--resume` from its latest checkpoint when one
# exists; finished runs, with final_eval.json, are skipped). Jobs run two at a time (one per core,
# each pinned to one torch/OpenBLAS thread); append ">> runs/<task>/<name>.log".
#   experiments/scripts/hierarchy_runs.sh antmaze|antpush|antfall|ant-u|groups|near|sub [seeds, default "0 1 2"]
#   experiments/scripts/hierarchy_runs.sh queue   # the runs issue 4 still needs, in the order of experiments/scripts/issue4_queue.txt
#   DRY=1 experiments/scripts/hierarchy_runs.sh queue   # list the jobs and their state, start nothing
#   JOBS=1 experiments/scripts/hierarchy_runs.sh queue  # one run at a time (default 2)
#   QUEUE=my_queue.txt experiments/scripts/hierarchy_runs.sh queue  # another job list, same format
#   ONLY='antmaze/graph_s[01]' experiments/scripts/hierarchy_runs.sh queue  # only the jobs whose run name matches (grep -E)
# A job also counts as done when its kept record (experiments/scripts/keep_runs.sh) has final_eval.json:
# a new machine has no runs/, and a finished run is not trained again.
# (near: HER future goals at most 50 steps ahead, configs/antmaze_graph_near.yaml;
#  sub: the planner's waypoints as the goals HER leaves alone, configs/antmaze_graph_sub.yaml)
# Afterwards: build/bin/dgrl compare runs/antmaze/* ; build/bin/dgrl plot runs/antmaze/* --out ...
# and, for the strict protocol, build/bin/dgrl eval RUN --protocol dhrl --episodes 50 per run.
set -euo pipefail
cd "$(dirname "$0")/../.."
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
# DGRL names the binary for new runs: a copy (e.g. runs/bin/dgrl-<commit>) lets build/ be rebuilt
# while runs go on. A run remembers its binary in runs/<task>/<name>.binary and resumes with it.
export DGRL=${DGRL:-build/bin/dgrl}
which=${1:?task: antmaze | antpush | antfall | ant-u | groups | near | sub | queue}
seeds=${2:-0 1 2}
jobs=()
if [[ $which == queue ]]; then
  # one job per line, "config|task/name|overrides"; '#' starts a comment; overrides
  # "extends=SRC total_steps=N" continue a finished run in a copy (run_one)
  while IFS= read -r line; do
    line=${line%%#*}
    [[ -n ${line// /} ]] && jobs+=("$(echo "$line" | sed 's/[[:space:]]*$//')")
  done <"${QUEUE:-experiments/scripts/issue4_queue.txt}"
  seeds=""
fi
done_record() { [[ -f runs/$1/final_eval.json || -f experiments/runs/$1/final_eval.json ]]; }
for seed in $seeds; do
  case $which in
    antmaze | antpush | antfall)
      for agent in graph dgrl_hrac hrac; do
        jobs+=("configs/${which}_$agent.yaml|$which/${agent}_s$seed|seed=$seed")
      done ;;
    ant-u)
      for agent in graph dgrl_ris ris; do
        jobs+=("configs/ant-u_$agent.yaml|ant-u/${agent}_s$seed|seed=$seed")
      done ;;
    near)
      jobs+=("configs/antmaze_graph_near.yaml|antmaze_absolute/graph_near_s$seed|seed=$seed") ;;
    sub)
      jobs+=("configs/antmaze_graph_sub.yaml|antmaze_absolute/graph_sub_s$seed|seed=$seed") ;;
    groups)
      # The seed's ablation over G (its Fig. 13: DGRL+HRAC on the Ant tasks). Not with the graph
      # planner: its nodes are the code tuples seen in replay, and with many groups nearly every
      # achieved goal is its own tuple (after 3k steps of AntMaze: 167 nodes at G = 2, 587 at
      # G = 8, 1623 at G = 32), so G would change the graph's granularity, not the representation
      # alone.
      for g in 2 4 8 16 32; do
        jobs+=("configs/antmaze_dgrl_hrac.yaml|antmaze_groups/dgrl_hrac_G${g}_s$seed|seed=$seed low.vq.groups=$g")
      done ;;
    *) echo "unknown task '$which' (antmaze | antpush | antfall | ant-u | groups | near | sub | queue)" >&2; exit 2 ;;
  esac
done
run_one() {
  IFS='|' read -r cfg name overrides <<<"$1"
  dir=runs/$name
  mkdir -p "$(dirname "$dir")"
  # One process per run directory. A run another process trains (a queue started again while an
  # earlier queue's runs go on) is waited for, then skipped once done or resumed: queues that go
  # down the same list keep as many runs going as one would.
  exec 9>"$dir.lock"
  if ! flock -n 9; then
    echo "$name: another process trains it; waiting"
    flock 9
  fi
  if done_record "$name"; then echo "skip $name (done)"; return; fi
  start=$(date +%s)
  # "extends=SRC total_steps=N": a finished run trained on to N steps in a copy of its directory
  # (SRC stays as it was, with its record), resumed with the binary SRC was trained with
  local src=
  for o in $overrides; do [[ $o == extends=* ]] && src=${o#extends=}; done
  if [[ -n $src && ! -f $dir/checkpoints/latest ]]; then
    local total=
    for o in $overrides; do [[ $o == total_steps=* ]] && total=$o; done
    if [[ -z $total || ! -f runs/$src/checkpoints/latest ]]; then
      echo "$name: extends=$src needs total_steps=N and runs/$src with a checkpoint" >&2; return
    fi
    rm -rf "$dir" "$dir.copying"
    cp -a "runs/$src" "$dir.copying"
    # its final evaluation is the source's: the extended run writes its own at the new end
    rm -f "$dir.copying"/final_eval*.json "$dir.copying"/eval_*.json "$dir.copying"/*plans.jsonl
    cp "runs/$src.binary" "$dir.binary"
    mv "$dir.copying" "$dir"
    "$(cat "$dir.binary")" train --resume "$dir" "$total" >>"$dir.log" 2>&1 || true
  elif [[ -f $dir/checkpoints/latest ]]; then
    bin=$DGRL
    [[ -f $dir.binary ]] && bin=$(cat "$dir.binary")
    "$bin" train --resume "$dir" >>"$dir.log" 2>&1 || true
  else
    rm -rf "$dir"
    echo "$DGRL" >"$dir.binary"
    # a new run reads its config as the frozen binary's commit had it (lanes.sh extracts
    # runs/bin/configs-<commit>/), so that later changes to configs/ do not reach it
    local frozen=${DGRL%/*}/configs-${DGRL##*dgrl-}
    [[ -d $frozen && $cfg == configs/* ]] && cfg=$frozen/${cfg#configs/}
    # shellcheck disable=SC2086
    "$DGRL" train "$cfg" $overrides --out "$dir" >>"$dir.log" 2>&1 || true
  fi
  echo "$name: $(( $(date +%s) - start )) s this call; $(tail -1 "$dir.log")"
}
export -f run_one done_record
if [[ -n ${ONLY:-} ]]; then
  kept=()
  for j in "${jobs[@]}"; do
    IFS='|' read -r _ name _ <<<"$j"
    if echo "$name" | grep -Eq -- "$ONLY"; then kept+=("$j"); fi
  done
  (( ${#kept[@]} )) || { echo "ONLY='$ONLY' matches no job" >&2; exit 2; }
  jobs=("${kept[@]}")
fi
# DRY=1: list the jobs (config|run|overrides) and their state, start nothing
if [[ ${DRY:-0} == 1 ]]; then
  for j in "${jobs[@]}"; do
    IFS='|' read -r _ name _ <<<"$j"
    state=new
    [[ -f runs/$name/checkpoints/latest ]] && state=resumable
    done_record "$name" && state=done
    echo "$j  [$state]"
  done
  exit 0
fi
# JOBS=1 trains one run at a time: two share the caches and memory bandwidth (on the 2026-12-14
# machine each moved at ~0.55-0.6x beside the other; on the 2026-12-17 Zen 5 at ~0.95-1x).
printf '%s\n' "${jobs[@]}" | xargs -P "${JOBS:-2}" -I{} bash -c 'run_one "$@"' _ {}
