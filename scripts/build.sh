#!/usr/bin/env bash
# Configures and builds dgrl (Release) into build/; the CLI ends up at build/bin/dgrl.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc --all)"
