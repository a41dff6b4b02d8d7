#!/usr/bin/env bash
# The main job: installs the packages, builds, and runs the embedded `paper` scenario.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
mkdir -p out
./build/auvtrack simulate --scenario paper --policy random --seed 1 --out out/trajectory.csv
echo "trajectory written to out/trajectory.csv" >&2
