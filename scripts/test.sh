#!/usr/bin/env bash
# The test suite: installs what is missing, builds, and runs every test not labelled slow.
#   scripts/test.sh            fast tests (what CI runs)
#   scripts/test.sh --all      also the slow (learning) tests
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
if [[ "${1:-}" == "--all" ]]; then
  ctest --test-dir build --output-on-failure -j2
else
  ctest --test-dir build --output-on-failure -j2 -LE slow
fi
