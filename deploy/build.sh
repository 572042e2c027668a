#!/usr/bin/env bash
# Configures and builds rockdem (Release, -O3 -march=native) into build/ with two jobs.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"${ROCKDEM_JOBS:-2}"
