#!/usr/bin/env bash
# README command (2): set up, build, and run the whole test suite under ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
bash deploy/build.sh
# Engine threads wait passively at barriers: tests share two cores (see service/cli/main.cpp).
export OMP_WAIT_POLICY=PASSIVE
cd build
ctest --output-on-failure --timeout 900 -j"${ROCKDEM_TEST_JOBS:-2}"
