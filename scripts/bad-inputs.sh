#!/usr/bin/env bash
# Feeds dgrl a list of mistaken inputs and records each one-line error and exit code as a
# Markdown table (docs/bad-inputs.md). Usage: scripts/bad-inputs.sh [path/to/dgrl]
set -uo pipefail
cd "$(dirname "$0")/.."
dgrl=${1:-build/bin/dgrl}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cfg=configs/pointmaze_u.yaml
printf 'env: pointmaze-u\nlow:\n  td3:\n    gamma: 2.0\n' >"$tmp/range.yaml"
printf 'trian:\n  warmup_steps: 5\n' >"$tmp/typo.yaml"
printf 'env: [unclosed\n' >"$tmp/syntax.yaml"
printf 'seed: abc\n' >"$tmp/type.yaml"
printf 'cell_size: 4\ngrid: |\n  #####\n  #S..#\n  ###.\n  #G..#\n  #####\n' >"$tmp/ragged.yaml"
printf 'cell_size: 4\ngrid: |\n  #####\n  #...#\n  #####\n' >"$tmp/nostart.yaml"
printf 'cell_size: 4\ngrid: |\n  #####\n  #S#G#\n  #####\n' >"$tmp/unreach.yaml"
printf 'cell_size: 4\ngrid: |\n  #####\n  #S.x#\n  #####\n' >"$tmp/symbol.yaml"
mkdir -p "$tmp/notrun"
cases=(
  "train $cfg nosuch.key=1 --out $tmp/r"
  "train $cfg low.td3.gamma=abc --out $tmp/r"
  "train $cfg low.vq.groups=0 --out $tmp/r"
  "train $cfg high_level=learned --out $tmp/r"
  "train $cfg total_steps=1.5 --out $tmp/r"
  "train $cfg low.td3.hidden=256,-1 --out $tmp/r"
  "train $tmp/range.yaml --out $tmp/r"
  "train $tmp/typo.yaml --out $tmp/r"
  "train $tmp/syntax.yaml --out $tmp/r"
  "train $tmp/type.yaml --out $tmp/r"
  "train /nonexistent.yaml --out $tmp/r"
  "train $cfg env=antmaze-nope --out $tmp/r"
  "train $cfg maze_file=$tmp/ragged.yaml --out $tmp/r"
  "train $cfg maze_file=$tmp/nostart.yaml --out $tmp/r"
  "train $cfg maze_file=$tmp/unreach.yaml --out $tmp/r"
  "train $cfg maze_file=$tmp/symbol.yaml --out $tmp/r"
  "train $cfg"
  "train --resume $tmp/notrun"
  "train --resume $tmp/notrun seed=3"
  "eval /nonexistent_run"
  "eval $tmp/notrun --episodes 0"
  "graph stats /nonexistent_run"
  "bench update --iters 0"
  "frobnicate"
)
echo "| command | exit | message |"
echo "|---|---|---|"
for c in "${cases[@]}"; do
  # shellcheck disable=SC2086
  msg=$($dgrl $c 2>&1 >/dev/null | head -3 | tr '\n' ' ' | sed "s|$tmp|/tmp/x|g; s/|/\\\\|/g")
  rc=$?
  # shellcheck disable=SC2086
  $dgrl $c >/dev/null 2>&1
  rc=$?
  echo "| \`dgrl ${c//$tmp//tmp/x}\` | $rc | ${msg% } |"
done
