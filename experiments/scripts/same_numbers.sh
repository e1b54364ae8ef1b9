#!/usr/bin/env bash
# Whether two dgrl binaries train the same numbers: each trains the same short runs (same seed,
# same configs), and their metrics.csv rows and TensorBoard scalars are compared with the time/
# columns left out, and their final evaluations with the timing, version and geodesic fields
# left out. For refactors
# that must not change what a run learns (the 2026-12-18 GoalAutoencoder was checked this way
# against the build before it: experiments/same_numbers/same_numbers.md). Exit 0 when every run matches, 1
# when one differs (its diff is printed).
#   experiments/scripts/same_numbers.sh OLD_BINARY [NEW_BINARY]     # NEW: $BUILD/bin/dgrl
#   BUILD=build-mine (default build): the build directory of the repository NEW comes from;
#   relative binary paths are taken from the directory the script is called in
#   CONFIGS='configs/pointmaze_u.yaml configs/antmaze_dgrl_hrac.yaml' experiments/scripts/same_numbers.sh ...
#   STEPS=6000 (default): 1000 warmup steps, then updates; a metrics row every sixth
#   OVERRIDES='hrac.adj_interval=2000': further config overrides for both sides (space-separated)
# Runs go to a temporary directory, removed at the end unless KEEP=1.
set -euo pipefail
(($# >= 1)) || { sed -n '2,15p' "$0"; exit 2; }
here=$PWD
cd "$(dirname "$0")/../.."
# binaries given relative to where the script was called; the default one inside the repository
absolute() { [[ $1 == /* ]] && echo "$1" || echo "$here/$1"; }
old=$(absolute "$1")
new=${2:+$(absolute "$2")}
new=${new:-$PWD/${BUILD:-build}/bin/dgrl}
for b in "$old" "$new"; do [[ -x $b ]] || { echo "$b: not an executable" >&2; exit 2; }; done
configs=${CONFIGS:-configs/pointmaze_u.yaml configs/pointmaze_u_dgrl_ris.yaml}
steps=${STEPS:-6000}
half=$((steps / 2)) sixth=$((steps / 6))
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
tmp=$(mktemp -d)
[[ ${KEEP:-0} == 1 ]] && echo "runs in $tmp" || trap 'rm -rf "$tmp"' EXIT
# a metrics row (losses, codebook use, the graph's size) every sixth of the run; a checkpoint
# at half, so that the learner's archive is written as in long runs
overrides=(total_steps="$steps" train.warmup_steps=1000 train.eval_interval="$sixth"
  train.checkpoint_interval="$half" train.eval_episodes=2 train.final_eval_episodes=3)
read -r -a extra <<<"${OVERRIDES:-}"
overrides+=("${extra[@]}")
# the metrics without the time/ columns (wall clock differs between any two runs), and only the
# columns the other run has too (a build may add a metric: 725859b added eval/mean_return)
numbers() {
  python3 - "$1" "$2" <<'EOF'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
other = next(csv.reader(open(sys.argv[2])))
keep = [i for i, name in enumerate(rows[0]) if not name.startswith("time/") and name in other]
for r in rows:
    print(",".join(r[i] for i in keep if i < len(r)))
EOF
}
# the metric columns one run has and the other does not
one_sided() {
  python3 - "$1" "$2" <<'EOF'
import csv, sys
a, b = (next(csv.reader(open(f))) for f in sys.argv[1:3])
print(" ".join(sorted(set(a) ^ set(b))))
EOF
}
# the final evaluation without what depends on the clock or the build, and without the OMPL
# geodesic oracle's length and path/geodesic (a time-limited PRM* on OMPL's process-wide random
# stream: not bit-reproducible across processes, docs/ARCHITECTURE.md)
outcome() {
  python3 - "$1" "$2" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
other = json.load(open(sys.argv[2]))
for k in list(j):
    if k.endswith("_ms_per_step") or k.endswith("_ms_per_decision") or k in ("dgrl", "cpu", "geodesic", "path_ratio") or k not in other:
        del j[k]
print(json.dumps(j, indent=1, sort_keys=True))
EOF
}
# the TensorBoard scalars without the time/ tags and without the metrics only one of the two runs
# has: "step tag value" per value, in file order
scalars() {
  python3 - "$1"/tb/events.out.tfevents.* "$1"/metrics.csv "$2"/metrics.csv <<'EOF'
import struct, sys
def varint(b, i):
    v = s = 0
    while True:
        x = b[i]; i += 1; v |= (x & 0x7f) << s; s += 7
        if x < 0x80: return v, i
def fields(b):  # (field number, value) of one protobuf message
    i = 0
    while i < len(b):
        key, i = varint(b, i)
        f, w = key >> 3, key & 7
        if w == 0: v, i = varint(b, i)
        elif w == 1: v = b[i:i + 8]; i += 8
        elif w == 5: v = b[i:i + 4]; i += 4
        elif w == 2: n, i = varint(b, i); v = b[i:i + n]; i += n
        else: raise SystemExit(f"{sys.argv[1]}: wire type {w}")
        yield f, v
import csv
one_sided = set(next(csv.reader(open(sys.argv[2])))) ^ set(next(csv.reader(open(sys.argv[3]))))
data = open(sys.argv[1], "rb").read()
i = 0
while i < len(data):
    (n,) = struct.unpack_from("<Q", data, i)
    event = data[i + 12:i + 12 + n]
    i += 16 + n
    step = 0
    for f, v in fields(event):
        if f == 2: step = v
        if f != 5: continue
        for _, value in fields(v):
            tag = val = None
            for vf, x in fields(value):
                if vf == 1: tag = x.decode()
                if vf == 2: (val,) = struct.unpack("<f", x)
            if not tag.startswith("time/") and tag not in one_sided: print(step, tag, repr(val))
EOF
}
status=0
for c in $configs; do
  name=$(basename "$c" .yaml)
  for side in old new; do
    bin=$old
    [[ $side == new ]] && bin=$new
    "$bin" train "$c" --out "$tmp/${name}_$side" "${overrides[@]}" >"$tmp/${name}_$side.log" 2>&1 ||
      { echo "$name: $bin train failed: $(tail -1 "$tmp/${name}_$side.log")"; exit 2; }
  done
  o=$tmp/${name}_old n=$tmp/${name}_new
  if diff <(numbers "$o/metrics.csv" "$n/metrics.csv") <(numbers "$n/metrics.csv" "$o/metrics.csv") &&
    diff <(scalars "$o" "$n") <(scalars "$n" "$o") &&
    diff <(outcome "$o/final_eval.json" "$n/final_eval.json") <(outcome "$n/final_eval.json" "$o/final_eval.json"); then
    only=$(one_sided "$o/metrics.csv" "$n/metrics.csv")
    echo "$name: same numbers ($steps steps, $(($(wc -l <"$n/metrics.csv") - 1)) metric rows, $(scalars "$n" "$o" | wc -l) scalars${only:+; in one build only: $only})"
  else
    echo "$name: the numbers differ (above)"
    status=1
  fi
done
exit $status
