#!/usr/bin/env bash
# The lower floors alone: configures core, graph and planning with every other part off
# (DGRL_BUILD_*=OFF) into build-floors/, which must neither look for libtorch nor MuJoCo, then
# builds them and runs their tests. CI runs it after scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-floors -DCMAKE_BUILD_TYPE=Release -DDGRL_BUILD_ENVS=OFF \
  -DDGRL_BUILD_LEARNING=OFF -DDGRL_BUILD_AGENT=OFF -DDGRL_BUILD_VIZ=OFF -DDGRL_BUILD_PYTHON=OFF \
  "$@" >/dev/null
if grep -qE "^(Torch|mujoco)_DIR:" build-floors/CMakeCache.txt; then
  echo "build-floors: the configure step looked for libtorch or MuJoCo" >&2
  exit 1
fi
cmake --build build-floors -j"$(nproc --all)"
OPENBLAS_NUM_THREADS=1 ctest --test-dir build-floors --output-on-failure -j2 -LE slow
