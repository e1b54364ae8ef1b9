#!/usr/bin/env bash
# The evaluations issue 4 reports for each finished Ant-maze run, beside its own final one: the
# same low level under the other high levels and protocols, 50 episodes each, with the binary the
# run was trained with (runs/<task>/<name>.binary). Evaluations already there are not run again.
#   experiments/scripts/final_evals.sh runs/antmaze/dgrl_hrac_s2 [more runs ...]
#   WAIT=1 experiments/scripts/final_evals.sh ...   # wait for each run's final_eval.json first
#   GOAL=X,Y for `dgrl graph stats --goal` (default: the evaluation goal of antmaze, 0,16, and
#   of ant-u, 2.25,7.5; other tasks: graph stats without --goal)
# Per run:
#   learned manager, strict protocol   eval RUN --protocol dhrl            (runs with one only)
#   (an evaluation the task does not have, say --protocol dhrl off antmaze, is reported and skipped)
#   graph planner, as trained / SGM    eval RUN --high-level graph [planner.prune_after=1]
#     pruning, each under both protocols  [--protocol dhrl]
#   on graphs of over 10^4 nodes, also   ... planner.prune_after=1 planner.time_limit_ms=0
#     with no search time limit
#   progress near a path node, too       ... planner.prune_after=1 planner.reach_radius=0.5
#                                        (and time_limit_ms=0 on graphs of over 10^4 nodes)
#   and with waypoints nearer, too       ... planner.reach_radius=0.5 planner.horizon=10
#   how the episodes ended (Ant tasks)   experiments/scripts/end_pose.py RUN/*plans.jsonl
#   where the goal's code decodes, and   dgrl graph stats RUN --goal $GOAL --goal-grid S
#     how far codes decode from goals over the maze's free space (antmaze: S = 1, ant-u: 0.5)
# Output: RUN/final_evals.txt (the end poses and graph stats) and the eval_*.json files `dgrl
# eval` writes; experiments/scripts/hierarchy_report.sh reads those.
set -euo pipefail
cd "$(dirname "$0")/../.."
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
(( $# )) || { sed -n '2,23p' "$0"; exit 2; }
for run in "$@"; do
  run=${run%/}
  [[ -f $run/config.yaml ]] || { echo "$run: not a run directory (no config.yaml)" >&2; exit 2; }
  while [[ ! -f $run/final_eval.json ]]; do
    [[ ${WAIT:-0} == 1 ]] || { echo "$run: not finished (no final_eval.json); WAIT=1 waits" >&2; exit 2; }
    sleep 60
  done
  bin=build/bin/dgrl
  [[ -f $run.binary ]] && bin=$(cat "$run.binary")
  env=$(sed -n 's/^env: *\([^ #]*\).*/\1/p' "$run/config.yaml")
  # the evaluation goal, and a grid spacing for the decoding error over the maze's free space
  case $env in
    antmaze) goal=${GOAL:-0,16} grid=1 ;;
    ant-u) goal=${GOAL:-2.25,7.5} grid=0.5 ;;
    *) goal=${GOAL:-} grid= ;;
  esac
  one() {  # one() FILE ARGS...: `dgrl eval RUN ARGS` unless RUN/FILE is there
    local file=$1; shift
    if [[ -f $run/$file ]]; then echo "$run/$file: there"; return; fi
    echo "$run: eval $*"
    local out
    if out=$("$bin" eval "$run" "$@" --episodes 50 2>&1); then
      grep -E '^success_rate' <<<"$out" || true
    else
      echo "$run: eval $* failed: $(tail -1 <<<"$out")"
    fi
  }
  if grep -qE '^high_level: learned' "$run/config.yaml"; then
    one 'eval_learned@dhrl.json' --protocol dhrl
  fi
  one 'eval_graph~prune_after=1.json' --high-level graph planner.prune_after=1
  one 'eval_graph@dhrl~prune_after=1.json' --high-level graph planner.prune_after=1 --protocol dhrl
  if ! grep -qE '^high_level: graph' "$run/config.yaml"; then
    one eval_graph.json --high-level graph
    one 'eval_graph@dhrl.json' --high-level graph --protocol dhrl
  fi
  # The planner's search budget (planner.time_limit_ms, 50 in the configs) is sized for graphs of
  # up to ~10^4 nodes (bench/results/planner.md); on larger ones (many code groups: G = 8 gave
  # 24,668 nodes, 1.39M edges) a search runs out of time and the agent is left chasing the goal,
  # so those graphs are also evaluated without the limit. (Builds from 2026-12-24 on have no
  # time budget and accept planner.time_limit_ms=0 as a no-op; for older binaries it matters.)
  # one checkpoint load (a minute for a large graph's run) gives the node count and the stats for
  # final_evals.txt; the current build: --goal is newer than most runs' binaries, and it only
  # reads the checkpoint
  stats=$(build/bin/dgrl graph stats "$run" ${goal:+--goal "$goal"} ${grid:+--goal-grid "$grid"})
  nodes=$(sed -n 's/^nodes \([0-9]*\) .*/\1/p' <<<"$stats")
  nolimit=() tag=
  if ((nodes > 10000)); then
    nolimit=(planner.time_limit_ms=0) tag=,time_limit_ms=0
    one 'eval_graph~prune_after=1,time_limit_ms=0.json' --high-level graph planner.prune_after=1 \
      planner.time_limit_ms=0
    one 'eval_graph@dhrl~prune_after=1,time_limit_ms=0.json' --high-level graph \
      planner.prune_after=1 planner.time_limit_ms=0 --protocol dhrl
  fi
  # A path node is a code cell (~0.1 m across at G = 8), which the ant steps over without its
  # code ever being the node's, so progress along the path also counts within
  # planner.reach_radius of a node's prototype (G = 8: 0.12 / 0.04 with the code alone, 0.98 /
  # 0.98 with 0.5; G = 2: no better; experiments/reach_radius/reach_radius.md)
  one "eval_graph~prune_after=1,reach_radius=0.5$tag.json" --high-level graph \
    planner.prune_after=1 planner.reach_radius=0.5 "${nolimit[@]}"
  one "eval_graph@dhrl~prune_after=1,reach_radius=0.5$tag.json" --high-level graph \
    planner.prune_after=1 planner.reach_radius=0.5 "${nolimit[@]}" --protocol dhrl
  # Waypoints at most 10 steps of path cost ahead rather than the configs' 20: the far ones make
  # the ant sprint, and a sprinting ant flips (G = 8, seed 0 at 1M: 12 of 50 episodes ended on
  # its back with 20, 3 with 10, 16 with 40; antmaze_groups_G8_s0_planner_settings.md)
  one "eval_graph~prune_after=1,reach_radius=0.5,horizon=10$tag.json" --high-level graph \
    planner.prune_after=1 planner.reach_radius=0.5 planner.horizon=10 "${nolimit[@]}"
  one "eval_graph@dhrl~prune_after=1,reach_radius=0.5,horizon=10$tag.json" --high-level graph \
    planner.prune_after=1 planner.reach_radius=0.5 planner.horizon=10 "${nolimit[@]}" \
    --protocol dhrl
  {
    if [[ $env == ant* ]]; then  # the ant's pose; other bodies cannot flip
      experiments/scripts/end_pose.py "$run"/*plans.jsonl
      echo
    fi
    echo "$stats"
  } >"$run/final_evals.txt.tmp" && mv "$run/final_evals.txt.tmp" "$run/final_evals.txt"
  echo "$run: $run/final_evals.txt"
done
