#!/usr/bin/env bash
# Environment and rendering throughput for every task (issue 3): env steps/s under random
# actions against raw mj_step on the same generated model (interleaved, best of 3), VecEnv scaling
# on antmaze, and rendering frames/s at 84x84 and 480x480. Writes bench/results/envs.md.
#   experiments/scripts/env_bench.sh [STEPS=3000]
set -euo pipefail
cd "$(dirname "$0")/../.."
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
steps=${1:-3000}
dgrl=build/bin/dgrl
out=bench/results/envs.md
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
{
  echo "# Environment and rendering throughput"
  echo
  echo "Command: \`experiments/scripts/env_bench.sh $steps\`; commit $(git rev-parse --short HEAD)$(git diff --quiet || echo ' (with uncommitted changes)'); machine: $(nproc --all) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load average at start: $(cut -d' ' -f1-3 /proc/loadavg); date $(date -u +%F)."
  echo
  echo "## Env steps/s against raw mj_step (one thread)"
  echo
  echo "Random actions, resets included; raw = the same number of env steps as bare \`mj_step\` calls"
  echo "(frame skip each) with random controls on the env's own generated model. Env and raw runs are"
  echo "interleaved, best of 3 each ($steps env steps per run)."
  echo
  echo "| task | env steps/s | raw mj_step (env steps/s) | ratio env / raw |"
  echo "|---|---|---|---|"
} >"$out"
for task in $($dgrl envs --json | python3 -c 'import json,sys; print(" ".join(sorted({e["name"] for e in json.load(sys.stdin)}, key=lambda n: n)))'); do
  n=$steps
  [[ $task == pointmaze-* ]] && n=$((steps * 30))
  $dgrl bench env --env "$task" --steps "$n" --json >"$tmp"
  python3 - "$tmp" >>"$out" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"| {j['env']} | {j['env_steps_per_s']:.0f} | {j['raw_mj_step_env_steps_per_s']:.0f} | {j['ratio_to_raw']:.3f} |")
PY
done
{
  echo
  echo "## VecEnv scaling (antmaze)"
  echo
  echo "| copies | threads | env steps/s | vs 1 copy, 1 thread |"
  echo "|---|---|---|---|"
} >>"$out"
$dgrl bench env --env antmaze --steps "$steps" --vec 1,2,4,8 --json >"$tmp"
python3 - "$tmp" >>"$out" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
for v in j["vec_env"]:
    print(f"| {v['num_envs']} | {v['threads']} | {v['env_steps_per_s']:.0f} | {v['speedup_vs_first']:.2f}x |")
PY
{
  echo
  echo "## Rendering (antmaze, render call only)"
  echo
  echo "| backend | size | camera | frames/s |"
  echo "|---|---|---|---|"
} >>"$out"
for backend in egl osmesa; do
  for size in 84 480; do
    for cam in top track; do
      if MUJOCO_GL=$backend $dgrl bench render --env antmaze --width $size --height $size \
        --camera $cam --frames 200 --json >"$tmp" 2>/dev/null; then
        python3 - "$tmp" "$backend" "$size" "$cam" >>"$out" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
fps = j.get("frames_per_s", j.get("fps"))
print(f"| {sys.argv[2]} | {sys.argv[3]}x{sys.argv[3]} | {sys.argv[4]} | {fps:.0f} |")
PY
      else
        echo "| $backend | ${size}x$size | $cam | unavailable |" >>"$out"
      fi
    done
  done
done
echo "wrote $out"
