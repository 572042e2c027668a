#!/usr/bin/env bash
# Configures and builds rockdem (Release, -O3, -march=native unless ROCKDEM_NATIVE=OFF: this
# machine's binaries; the installable package is built portable, see deploy/README.md) into
# build/ with two jobs.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DROCKDEM_NATIVE="${ROCKDEM_NATIVE:-ON}" >/dev/null
cmake --build build -j"${ROCKDEM_JOBS:-2}"
