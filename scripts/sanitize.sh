#!/usr/bin/env bash
# scripts/sanitize.sh [CTEST_ARGS...]
# Configures ./build-asan with AUVTRACK_SANITIZE=ON (GCC, AddressSanitizer + UBSan, LibTorch and
# the Python module included), builds everything and runs the whole ctest suite (GoogleTest,
# CLI, Python) with the suppressions of sanitizers/ (third-party code only, each explained there).
# Extra arguments go to ctest (e.g. -R cli). Environment: SANITIZE_BUILD_DIR (build-asan),
# SANITIZE_JOBS (build and test parallelism, nproc). docs/reliability.md has the details.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=${SANITIZE_BUILD_DIR:-build-asan}
jobs=${SANITIZE_JOBS:-$(nproc)}

export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$root}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# -O1 -g: readable stacks at a bearable speed; assertions on.
cmake -S . -B "$build" -DAUVTRACK_SANITIZE=ON -DAUVTRACK_WITH_TORCH=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  "${launcher[@]}" >/dev/null
cmake --build "$build" -j"$jobs"

# Every sanitizer report fails its test (UBSan aborts, see AUVTRACK_SANITIZE in CMakeLists.txt).
# The Python test gets LD_PRELOAD of libasan and detect_leaks=0 from its ctest properties.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:suppressions=$root/sanitizers/asan.supp${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$root/sanitizers/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$root/sanitizers/ubsan.supp${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
cd "$build"
ctest --output-on-failure -j"$jobs" "$@"
