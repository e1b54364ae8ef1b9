#!/usr/bin/env bash
# One update on 1 and 2 compute threads (train.threads; `dgrl bench update --threads`), against the
# Python/PyTorch peer (bench/python/td3_update.py) with OPENBLAS_NUM_THREADS at the same count and
# one torch thread, alternating, in one process each. Writes bench/results/threads.md.
# Run it on an idle machine (PAUSE="PID ..." stops those processes for its duration).
#   experiments/scripts/threads_bench.sh            # REPS=3
set -euo pipefail
cd "$(dirname "$0")/../.."
out=bench/results/threads.md
reps=${REPS:-3}
[[ -n ${PAUSE:-} ]] && kill -STOP $PAUSE && trap 'kill -CONT $PAUSE' EXIT
# the fastest kernel set measured here unless one is chosen (Haswell, which one machine's
# environment pins, counts as unset, as in lanes.sh)
core=${OPENBLAS_CORETYPE:-}
[[ -z $core || $core == Haswell ]] && core=$(env -u OPENBLAS_CORETYPE build/bin/dgrl bench blas --best)
export OPENBLAS_CORETYPE=$core
ups() { python3 -c 'import json,sys; print(json.load(sys.stdin)["updates_per_s"])'; }
{
  echo "# Compute threads of one update"
  echo
  echo "- command: \`experiments/scripts/threads_bench.sh\` (REPS=$reps), $(date -u +%F)"
  echo "- commit: $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- learning src || echo ' (with uncommitted changes)')"
  echo "- machine: $(nproc --all) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), OPENBLAS_CORETYPE=$core; other runs stopped while it ran"
  echo "- C++: \`dgrl bench update --threads T\` (train.threads T: at 2 the twin critics run side by side, each product on one OpenBLAS thread; Adam kernel $(build/bin/dgrl bench update --iters 1 --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["adam_kernel"])'));"
  echo "  Python: \`OPENBLAS_NUM_THREADS=T td3_update.py --threads 1\`; medians of $reps alternating runs"
  echo
  echo "| hidden | batch | bottleneck | C++ 1 thread | C++ 2 threads | 2 / 1 | Python 1 | Python 2 | C++ / Python at 1 |"
  echo "|---|---|---|---|---|---|---|---|---|"
} >"$out.tmp"
for s in "300,300 128 0 400" "300,300 128 1 300" "256,256 256 0 300" "1024,1024 1024 0 20"; do
  read -r h b bn it <<<"$s"
  flag=()
  [[ $bn == 1 ]] && flag=(--bottleneck)
  c1=() c2=() p1=() p2=()
  for _ in $(seq "$reps"); do
    for t in 1 2; do
      v=$(build/bin/dgrl bench update --hidden "$h" --batch "$b" --iters "$it" --threads "$t" "${flag[@]}" --json | ups)
      eval "c$t+=($v)"
      if [[ $bn == 0 ]]; then
        v=$(OPENBLAS_NUM_THREADS=$t /usr/bin/python3 bench/python/td3_update.py --hidden "$h" --batch "$b" --iters "$it" --threads 1 --json | ups)
        eval "p$t+=($v)"
      fi
    done
  done
  python3 - "$h" "$b" "$bn" "${c1[*]}" "${c2[*]}" "${p1[*]:-}" "${p2[*]:-}" >>"$out.tmp" <<'PY'
import statistics as st, sys
h, b, bn, *cols = sys.argv[1:]
m = [st.median(float(x) for x in c.split()) if c.strip() else None for c in cols]
f = lambda v: "-" if v is None else f"{v:.1f}"
ratio = f"{m[1] / m[0]:.2f}"
vs = "-" if m[2] is None else f"{m[0] / m[2]:.2f}"
print(f"| {h} | {b} | {'yes' if bn == '1' else 'no'} | {f(m[0])} | {f(m[1])} | {ratio} | {f(m[2])} | {f(m[3])} | {vs} |")
PY
done
mv "$out.tmp" "$out"
cat "$out"
