#!/usr/bin/env bash
# The test suite: installs what is missing, builds, and runs every test not labelled slow.
#   scripts/test.sh            fast tests (what CI runs)
#   scripts/test.sh --all      also the slow (learning) tests
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
# The Slurm sweep test (tests/cli/slurm_sweep_test.cpp) runs against a real one-node cluster on
# localhost, started here when it can be (root, the packages of install-deps.sh); without one it
# skips and says so.
if [[ $(id -u) -eq 0 ]] && slurm_env=$(scripts/slurm-local.sh start); then
  eval "$slurm_env"
  trap 'scripts/slurm-local.sh stop >/dev/null' EXIT
else
  echo "test.sh: no local Slurm cluster (needs root); the Slurm sweep test will skip" >&2
fi
if [[ "${1:-}" == "--all" ]]; then
  ctest --test-dir build --output-on-failure -j2
else
  ctest --test-dir build --output-on-failure -j2 -LE slow
fi
