#!/usr/bin/env bash
# Builds the libFuzzer harnesses (bench/fuzz, clang, ASan + UBSan) into build-fuzz/ and runs each
# for a fixed budget from its seed corpus (bench/fuzz/corpus/<parser>; new inputs go to
# build-fuzz/corpus/, so the tree stays clean), then writes bench/results/fuzz.md with the
# executions and findings of each. A finding (crash, sanitizer report, escaped non-dgrl
# exception, multi-line error) leaves its input under build-fuzz/findings/ and exits non-zero.
#   scripts/fuzz.sh [SECONDS_PER_PARSER=60]
set -euo pipefail
cd "$(dirname "$0")/.."
budget=${1:-60}
scripts/install-deps.sh --fuzz
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DDGRL_FUZZ=ON -DDGRL_BUILD_TESTS=OFF >/dev/null
parsers=(maze config graph checkpoint)
targets=()
for p in "${parsers[@]}"; do targets+=("${p}_fuzz"); done
cmake --build build-fuzz -j"$(nproc --all)" --target "${targets[@]}"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
out=bench/results/fuzz.md
rows=""
status=0
for p in "${parsers[@]}"; do
  corpus=build-fuzz/corpus/$p
  findings=build-fuzz/findings/$p
  rm -rf "$findings"
  mkdir -p "$corpus" "$findings"
  log=build-fuzz/$p.log
  set +e
  "build-fuzz/bin/${p}_fuzz" "$corpus" "bench/fuzz/corpus/$p" -max_total_time="$budget" \
    -timeout=5 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
    -artifact_prefix="$findings/" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  n_findings=$(find "$findings" -type f | wc -l)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo "?")
  corpus_n=$(find "$corpus" -type f | wc -l)
  verdict="clean"
  if [ "$rc" -ne 0 ] || [ "$n_findings" -gt 0 ]; then
    verdict="FINDING (exit $rc, see $findings)"
    status=1
  fi
  echo "$p: $execs executions, coverage $cov, corpus $corpus_n, $verdict"
  rows+="| $p | $budget | $execs | $cov | $corpus_n | $n_findings | $verdict |"$'\n'
done

{
  echo "# Fuzzing the parsers"
  echo
  echo "Command: \`scripts/fuzz.sh $budget\` (libFuzzer from clang $(clang --version | head -1 | grep -o '[0-9][0-9.]*' | head -1), ASan + UBSan, -max_len=4096, -timeout=5)."
  echo "Commit: $(git rev-parse --short HEAD)$(git diff --quiet || echo ' (with uncommitted changes)'); machine: $(nproc --all) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); date: $(date -u +%F)."
  echo
  echo "A harness fails on a crash, a hang (> 5 s), a sanitizer report, an exception that is not"
  echo "dgrl::Error, or an error message with more than one line (bench/fuzz/fuzz_main.h)."
  echo
  echo "| parser | seconds | executions | coverage (edges) | corpus | findings | result |"
  echo "|---|---|---|---|---|---|---|"
  printf "%s" "$rows"
} >"$out"
echo "wrote $out"
exit $status
