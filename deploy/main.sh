#!/usr/bin/env bash
# README command (1): set up, build, and run the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
bash deploy/build.sh
exec ./build/service/rockdem --help
