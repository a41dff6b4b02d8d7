#!/usr/bin/env bash
# Installs the packages, builds everything and runs all tests (GoogleTest, CLI, Python).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
cd build
ctest --output-on-failure -j"$(nproc)"
