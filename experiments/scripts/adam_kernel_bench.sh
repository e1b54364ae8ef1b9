#!/usr/bin/env bash
# One TD3 update with Adam's baseline kernel (DGRL_ADAM_KERNEL=generic, four floats at a time)
# against the widest one this CPU runs (learning/adam_kernel.h), alternating, one process each,
# same build and OpenBLAS kernel set. Writes bench/results/adam_kernel.md. Run it on an idle
# machine (PAUSE="PID ..." stops those processes for its duration).
#   experiments/scripts/adam_kernel_bench.sh            # REPS=5
set -euo pipefail
cd "$(dirname "$0")/../.."
out=bench/results/adam_kernel.md
reps=${REPS:-5}
dgrl=${DGRL:-build/bin/dgrl}
[[ -n ${PAUSE:-} ]] && kill -STOP $PAUSE && trap 'kill -CONT $PAUSE' EXIT
core=${OPENBLAS_CORETYPE:-}
[[ -z $core || $core == Haswell ]] && core=$(env -u OPENBLAS_CORETYPE "$dgrl" bench blas --best)
export OPENBLAS_CORETYPE=$core
best=$("$dgrl" bench update --iters 1 --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["adam_kernel"])')
ups() { python3 -c 'import json,sys; print(json.load(sys.stdin)["updates_per_s"])'; }
{
  echo "# Adam's kernel: the baseline build's four floats at a time against the CPU's widest"
  echo
  echo "- command: \`experiments/scripts/adam_kernel_bench.sh\` (REPS=$reps), $(date -u +%F)"
  echo "- build: $("$dgrl" --version)"
  echo "- machine: $(nproc --all) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), OPENBLAS_CORETYPE=$core, one thread; load at start $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "- \`DGRL_ADAM_KERNEL=K dgrl bench update --hidden H --batch B [--bottleneck]\`, K = generic and $best in turn; medians of $reps"
  echo
  echo "| hidden | batch | bottleneck | generic | $best | $best / generic |"
  echo "|---|---|---|---|---|---|"
} >"$out.tmp"
for s in "300,300 128 0 1500" "300,300 128 1 1200"; do
  read -r h b bn it <<<"$s"
  flag=()
  [[ $bn == 1 ]] && flag=(--bottleneck)
  g=() w=()
  for _ in $(seq "$reps"); do
    g+=("$(DGRL_ADAM_KERNEL=generic "$dgrl" bench update --hidden "$h" --batch "$b" --iters "$it" "${flag[@]}" --json | ups)")
    w+=("$(DGRL_ADAM_KERNEL=$best "$dgrl" bench update --hidden "$h" --batch "$b" --iters "$it" "${flag[@]}" --json | ups)")
  done
  python3 - "$h" "$b" "$bn" "${g[*]}" "${w[*]}" >>"$out.tmp" <<'PY'
import statistics as st, sys
h, b, bn, g, w = sys.argv[1:]
mg, mw = (st.median(float(x) for x in c.split()) for c in (g, w))
print(f"| {h} | {b} | {'yes' if bn == '1' else 'no'} | {mg:.1f} | {mw:.1f} | {mw / mg:.2f} |")
PY
done
mv "$out.tmp" "$out"
cat "$out"
