#!/usr/bin/env bash
# Feeds dgrl a list of mistaken inputs and records each one-line error and exit code as a
# Markdown table (docs/bad-inputs.md). Usage: scripts/bad-inputs.sh [path/to/dgrl]
set -uo pipefail
cd "$(dirname "$0")/.."
dgrl=${1:-build/bin/dgrl}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cfg=configs/pointmaze_u.yaml
printf 'env: pointmaze-u\nlow:\n  actor_critic:\n    gamma: 2.0\n' >"$tmp/range.yaml"
printf 'trian:\n  warmup_steps: 5\n' >"$tmp/typo.yaml"
printf 'env: [unclosed\n' >"$tmp/syntax.yaml"
printf 'seed: abc\n' >"$tmp/type.yaml"
printf 'cell_size: 4\ngrid: |\n  #####\n  #S..#\n  ###.\n  #G..#\n  #####\n' >"$tmp/ragged.yaml"
printf 'cell_size: 4\ngrid: |\n  #####\n  #...#\n  #####\n' >"$tmp/nostart.yaml"
printf 'cell_size: 4\ngrid: |\n  #####\n  #S#G#\n  #####\n' >"$tmp/unreach.yaml"
printf 'cell_size: 4\ngrid: |\n  #####\n  #S.x#\n  #####\n' >"$tmp/symbol.yaml"
mkdir -p "$tmp/notrun"
# a real tiny run, then damaged copies of it
tiny="total_steps=600 train.warmup_steps=200 train.eval_interval=300 train.eval_episodes=1
  train.final_eval_episodes=1 train.checkpoint_interval=300 train.graph_interval=200
  low.actor_critic.hidden=16 low.actor_critic.batch_size=16 planner.min_nodes=2 replay.capacity=5000"
# shellcheck disable=SC2086
$dgrl train $cfg $tiny train.keep_checkpoints=1 --out "$tmp/run" >/dev/null 2>&1
for d in trunc flipped edited version header; do cp -r "$tmp/run" "$tmp/$d"; done
$dgrl export "$tmp/run" --out "$tmp/model" >/dev/null 2>&1
ck() { echo "$1/checkpoints/$(cat "$1/checkpoints/latest")"; }
truncate -s 5000 "$(ck "$tmp/trunc")"
printf '\x00' | dd of="$(ck "$tmp/flipped")" bs=1 seek=3000 conv=notrunc status=none
sed -i 's/^seed: 0/seed: 5/' "$tmp/edited/config.yaml"
printf '\x09' | dd of="$(ck "$tmp/version")" bs=1 seek=8 conv=notrunc status=none
sed -i '1s/$/,eval\/made_up/' "$tmp/header/metrics.csv"
printf 'config: %s\nout: %s/sw\nseeds: [0]\ngrid:\n  low.actor_critic.gama: [0.9]\n' "$cfg" "$tmp" \
  >"$tmp/sweep.yaml"
printf 'config: %s\nseeds: [0]\nworkers: 2\n' "$cfg" >"$tmp/sweep_key.yaml"
cases=(
  "train $cfg nosuch.key=1 --out $tmp/r"
  "train $cfg low.actor_critic.gamma=abc --out $tmp/r"
  "train $cfg low.vq.groups=0 --out $tmp/r"
  "train $cfg high_level=bogus --out $tmp/r"
  "train $cfg total_steps=1.5 --out $tmp/r"
  "train $cfg low.actor_critic.hidden=256,-1 --out $tmp/r"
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
  "train $cfg --out /proc/dgrl_run"
  "train $cfg env_protocol=xyz --out $tmp/r"
  "train $cfg env=antmaze env_protocol=xyz --out $tmp/r"
  "train $cfg planner.time_limit_ms=20 --out $tmp/r"
  "train $cfg train.on_nonfinite=ignore --out $tmp/r"
  "train --resume $tmp/trunc"
  "train --resume $tmp/flipped"
  "train --resume $tmp/edited"
  "eval $tmp/version"
  "graph export $tmp/run --format bmp --out $tmp/g.bmp"
  "graph export $tmp/run --format svg --checkpoint 123 --out $tmp/g.svg"
  "plot $tmp/run --metric eval/nope --out $tmp/p.svg"
  "plot $tmp/run --out $tmp/p.jpg"
  "sweep $tmp/sweep.yaml"
  "sweep $tmp/sweep_key.yaml"
  "sweep /nonexistent_sweep.yaml"
  "envs show antmaze --protocol nope"
  "envs show nosuchtask"
  "train $cfg low.algo=ppo --out $tmp/r"
  "train $cfg planner.geometry=maps --out $tmp/r"
  "train $cfg hrac.k=0 high_level=learned --out $tmp/r"
  "eval $tmp/run --high-level learned --episodes 1"
  "eval $tmp/run --protocol nope --episodes 1"
  "compare /nonexistent_run_dir"
  "compare $tmp/notrun"
  "bench agents /nonexistent.yaml"
  "train $cfg replay.goal_source=subgoals --out $tmp/r"
  "train $cfg planner.explore_frontier=0.5 --out $tmp/r"
  "train --resume $tmp/header"
  "eval $tmp/run low.actor_critic.gamma=0.5 --episodes 1"
  "eval $tmp/run planner.horizon=ten --episodes 1"
  "eval $tmp/run planner.recover_steps=30 --episodes 1"
  "train $cfg planner.geometry=maze --out $tmp/r"
  "export /nonexistent_run --out $tmp/m"
  "export $tmp/run --out $tmp/model"
  "export $tmp/run --checkpoint 123 --out $tmp/m"
  "train --resume $tmp/model"
  "eval $tmp/model planner.geometry=octomap --episodes 1"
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
