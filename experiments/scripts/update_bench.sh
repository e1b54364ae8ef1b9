#!/usr/bin/env bash
# Low-level TD3 update throughput: `dgrl bench update` (C++/libtorch) against the same update in
# Python/PyTorch (bench/python/td3_update.py, Debian's python3-torch over the same libtorch), run
# alternately in the same session so the ratio is measured under the same machine load.
# Writes bench/results/update_bench.md.  Needs: scripts/install-deps.sh --bench
set -euo pipefail
cd "$(dirname "$0")/../.."
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
# dgrl replaces OpenBLAS's kernels when OpenBLAS misreads the CPU (tuning/blas.h); Python would
# keep the fallback, so both sides get the kernels dgrl ends up with.
OPENBLAS_CORETYPE=$(build/bin/dgrl bench update --hidden 8 --batch 2 --iters 1 --json |
  python3 -c 'import json,sys; print(json.load(sys.stdin)["blas_core"])')
export OPENBLAS_CORETYPE
reps=${REPS:-5}
iters=${ITERS:-500}
out=bench/results/update_bench.md
sizes=("300,300 128 30 2 8" "256,256 256 4 2 2")
{
  echo "# Low-level TD3 update throughput"
  echo
  echo "- command: \`experiments/scripts/update_bench.sh\` (REPS=$reps ITERS=$iters)"
  echo "- commit: $(git rev-parse --short HEAD)"
  echo "- machine: $(nproc --all) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
  echo "- one torch thread, OPENBLAS_NUM_THREADS=1, libtorch $(dpkg-query -W -f='${Version}' libtorch-dev), BLAS $(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3), OPENBLAS_CORETYPE=$OPENBLAS_CORETYPE for both"
  echo "- C++ and Python runs alternate; the ratio is the median of per-pair ratios"
  echo
  echo "| hidden | batch | obs | goal | act | C++ updates/s (median) | Python updates/s (median) | ratio C++/Python (median of pairs) |"
  echo "|---|---|---|---|---|---|---|---|"
} >"$out.tmp"
for s in "${sizes[@]}"; do
  read -r h b o g a <<<"$s"
  cpp=() py=()
  for _ in $(seq "$reps"); do
    cpp+=("$(build/bin/dgrl bench update --hidden "$h" --batch "$b" --obs-dim "$o" --goal-dim "$g" \
      --act-dim "$a" --iters "$iters" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["updates_per_s"])')")
    py+=("$(/usr/bin/python3 bench/python/td3_update.py --hidden "$h" --batch "$b" --obs-dim "$o" \
      --goal-dim "$g" --act-dim "$a" --iters "$iters" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["updates_per_s"])')")
  done
  python3 - "$h" "$b" "$o" "$g" "$a" "${cpp[*]}" "${py[*]}" >>"$out.tmp" <<'PY'
import statistics, sys
h, b, o, g, a, c, p = sys.argv[1:]
c = [float(x) for x in c.split()]
p = [float(x) for x in p.split()]
r = statistics.median(x / y for x, y in zip(c, p))
print(f"| {h} | {b} | {o} | {g} | {a} | {statistics.median(c):.1f} | {statistics.median(p):.1f} | {r:.2f} |")
print(f"<!-- raw C++ {c} Python {p} -->")
PY
done
mv "$out.tmp" "$out"
cat "$out"
