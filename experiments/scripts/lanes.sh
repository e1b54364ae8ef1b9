#!/usr/bin/env bash
# Starts issue 4's run queue (experiments/scripts/issue4_queue.txt) in the background, two runs at a
# time, detached from the shell, unless it is running already. A session's end stops its processes;
# runs/ (checkpoints every 20k steps) stays while the machine does (2026-12-17 to 2026-12-18), so start it
# again first thing in a session: every interrupted run resumes from its latest checkpoint with the
# binary it began with. A new machine starts without runs/ (2026-12-18): keep_runs.sh before a
# session ends saves each run's curve, not its checkpoints (hundreds of MB with the replay).
#   experiments/scripts/lanes.sh            # new runs with a copy of build/bin/dgrl, runs/bin/dgrl-<commit>
#   DGRL=runs/bin/dgrl-abc1234 experiments/scripts/lanes.sh
#   JOBS=1 experiments/scripts/lanes.sh     # one run at a time
#   RESTART=1 experiments/scripts/lanes.sh  # a running queue's shell and xargs stop (its runs go on) and a
#                                     # new queue starts: e.g. new runs with a new build, or a changed
#                                     # queue file; its lanes wait for the old queue's runs
# Log: runs/queue.log; each run's own output: runs/<task>/<name>.log.
set -euo pipefail
cd "$(dirname "$0")/../.."
if [[ ${RESTART:-0} == 1 ]]; then
  for q in $(pgrep -f "hierarchy_runs.sh queue" || true); do
    # xargs first, so that it starts nothing more; its children (the runs) are left alone
    pkill -TERM -P "$q" -x xargs || true
    kill -TERM "$q" 2>/dev/null || true
  done
  sleep 1
fi
if pgrep -f "hierarchy_runs.sh queue" >/dev/null; then
  echo "the queue is running already:"; pgrep -fa "hierarchy_runs.sh queue|dgrl-.* train"; exit 0
fi
if [[ -z ${DGRL:-} ]]; then
  [[ -x build/bin/dgrl ]] || { echo "build/bin/dgrl is missing: build it (README) or set DGRL" >&2; exit 2; }
  commit=$(build/bin/dgrl --version | sed -n 's/.*+\([0-9a-f]*\).*/\1/p' | head -1)
  [[ -n $commit ]] || { echo "build/bin/dgrl --version names no commit; set DGRL" >&2; exit 2; }
  mkdir -p runs/bin
  DGRL=runs/bin/dgrl-$commit
  [[ -x $DGRL ]] || cp build/bin/dgrl "$DGRL"
fi
# the configs as the binary's commit had them, read by every new run of the queue
frozen=${DGRL%/*}/configs-${DGRL##*dgrl-}
if [[ ! -d $frozen ]] && git cat-file -e "${DGRL##*dgrl-}^{commit}" 2>/dev/null; then
  mkdir -p "$frozen.tmp" && git archive "${DGRL##*dgrl-}" configs | tar -x -C "$frozen.tmp" --strip-components=1
  mv "$frozen.tmp" "$frozen"
fi
[[ -x $DGRL ]] || { echo "DGRL=$DGRL is not an executable" >&2; exit 2; }
# The OpenBLAS kernel set that runs dgrl's updates fastest on this machine, measured (`dgrl bench
# blas --best`, ~45 s) unless OPENBLAS_CORETYPE is set (Haswell, which one machine's environment
# pinned, counts as unset). Measured, not ranked by generation: SkylakeX ran a TD3 update 1.34x
# faster than Haswell on an AVX-512 Zen 5, SandyBridge 1.46x faster than Zen on an AVX2 "AMD
# EPYC" VM (bench/results/agents_cost.md). The current build measures it: the choice is the
# machine's, and older binaries have no `bench blas`.
if [[ -z ${OPENBLAS_CORETYPE:-} || $OPENBLAS_CORETYPE == Haswell ]]; then
  if best=$(env -u OPENBLAS_CORETYPE build/bin/dgrl bench blas --best 2>/dev/null); then
    export OPENBLAS_CORETYPE=$best
  elif grep -qw avx512f /proc/cpuinfo; then
    export OPENBLAS_CORETYPE=SkylakeX
  fi
fi
mkdir -p runs
echo "$(date -u +%FT%TZ) lanes: JOBS=${JOBS:-2} DGRL=$DGRL OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-}" >>runs/queue.log
JOBS=${JOBS:-2} DGRL=$DGRL setsid nohup experiments/scripts/hierarchy_runs.sh queue >>runs/queue.log 2>&1 </dev/null &
echo "queue started (pid $!), DGRL=$DGRL; follow it with: tail -f runs/queue.log"
