#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
# Builds the fuzz targets with ASan + UBSan (docs/reliability.md): ./build-fuzz with clang and
# libFuzzer (scenario_fuzz, train_config_fuzz, cli_args_fuzz) and ./build-fuzz-afl with AFL++'s
# GCC mode (checkpoint_header_fuzz, which needs LibTorch, which clang cannot compile in C++20).
# It writes the seed corpora, replays fuzz/regressions/<target>/, then runs each target (default:
# all) for SECONDS_PER_TARGET seconds (default 60), one after another, and prints executions,
# exec/s and findings per target. Installs clang, libFuzzer's runtime and AFL++ when missing.
#
# The working corpus (<build>/fuzz/corpus/<target>, AFL++: <build>/fuzz/afl/<target>) is kept, so
# a rerun continues from it. Findings go to <build>/fuzz/artifacts/<target>/ (libFuzzer: crash-*,
# leak-*, timeout-*, oom-*; AFL++: its crashes/ and hangs/ files), logs to
# <build>/fuzz/logs/<target>.log. Exit status 1 when a regression input or a run failed.
# Environment: FUZZ_BUILD_DIR (build-fuzz), FUZZ_AFL_BUILD_DIR (build-fuzz-afl), FUZZ_JOBS (build
# parallelism, nproc), FUZZ_FLAGS (extra libFuzzer flags, e.g. "-runs=1000000").
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=${1:-60}
shift || true
build=${FUZZ_BUILD_DIR:-build-fuzz}
afl_build=${FUZZ_AFL_BUILD_DIR:-build-fuzz-afl}
afl_targets=(checkpoint_header_fuzz)

scripts/install-deps.sh
need=()
for p in clang libclang-rt-14-dev afl++; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if ((${#need[@]})); then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

targets=("$@")
if ((${#targets[@]} == 0)); then
  targets=(scenario_fuzz train_config_fuzz cli_args_fuzz "${afl_targets[@]}")
fi
libfuzzer_targets=()
afl_selected=()
for t in "${targets[@]}"; do
  case "$t" in
    checkpoint_header_fuzz) afl_selected+=("$t") ;;
    scenario_fuzz | train_config_fuzz | cli_args_fuzz) libfuzzer_targets+=("$t") ;;
    *) echo "fuzz: unknown target '$t' (scenario_fuzz train_config_fuzz cli_args_fuzz checkpoint_header_fuzz)" >&2
       exit 2 ;;
  esac
done

export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$root}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# -O1 with assertions on (no NDEBUG): what libFuzzer's documentation recommends.
common=(-DAUVTRACK_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g"
  -DAUVTRACK_BUILD_TESTS=OFF -DAUVTRACK_BUILD_BENCH=OFF -DAUVTRACK_BUILD_PYTHON=OFF)
jobs=${FUZZ_JOBS:-$(nproc)}
if ((${#libfuzzer_targets[@]})); then
  CC=clang CXX=clang++ cmake -S . -B "$build" "${common[@]}" -DAUVTRACK_FUZZ_ENGINE=libfuzzer \
    "${launcher[@]}" >/dev/null
  cmake --build "$build" -j"$jobs" --target fuzz_make_corpus "${libfuzzer_targets[@]}"
  rm -rf "$build/fuzz/seeds"
  "$build/fuzz/fuzz_make_corpus" "$build/fuzz/seeds"
fi
if ((${#afl_selected[@]})); then
  AFL_QUIET=1 CC=afl-gcc CXX=afl-g++ cmake -S . -B "$afl_build" "${common[@]}" \
    -DAUVTRACK_FUZZ_ENGINE=afl "${launcher[@]}" >/dev/null
  AFL_QUIET=1 cmake --build "$afl_build" -j"$jobs" --target fuzz_make_checkpoint_corpus "${afl_selected[@]}"
  rm -rf "$afl_build/fuzz/seeds"
  "$afl_build/fuzz/fuzz_make_checkpoint_corpus" "$afl_build/fuzz/seeds"
fi

# Sanitizers: every report aborts; third-party suppressions as explained in sanitizers/*.supp.
# symbolize=0 under AFL++ (which requires it of every sanitizer); findings are symbolized when
# replayed.
asan_base="abort_on_error=1:detect_leaks=1:suppressions=$root/sanitizers/asan.supp"
export LSAN_OPTIONS="suppressions=$root/sanitizers/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:abort_on_error=1:suppressions=$root/sanitizers/ubsan.supp${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export ASAN_OPTIONS="$asan_base${ASAN_OPTIONS:+:$ASAN_OPTIONS}"

status=0
summary=()
for t in "${targets[@]}"; do
  dir=$build
  engine=libfuzzer
  if [[ " ${afl_targets[*]} " == *" $t "* ]]; then dir=$afl_build; engine=afl; fi
  work=$dir/fuzz
  bin=$work/$t
  seeds=$work/seeds/$t
  artifacts=$work/artifacts/$t
  log=$work/logs/$t.log
  mkdir -p "$artifacts" "$(dirname "$log")" "$seeds"
  # Files the targets write (checkpoint inputs) stay inside the build folder.
  export TMPDIR=$(realpath -m "$work/tmp")
  mkdir -p "$TMPDIR"

  # Every kept reproducer must pass (the bug it found is fixed and stays fixed).
  regressions=()
  if [ -d "fuzz/regressions/$t" ]; then
    while IFS= read -r -d '' f; do regressions+=("$f"); done \
      < <(find "fuzz/regressions/$t" -type f -print0 | sort -z)
  fi
  if ((${#regressions[@]})); then
    if "$bin" "${regressions[@]}" >"$work/logs/$t.regressions.log" 2>&1; then
      echo "$t: ${#regressions[@]} regression inputs pass"
    else
      echo "$t: a regression input FAILS (see $work/logs/$t.regressions.log)"
      status=1
    fi
  fi

  echo "$t: fuzzing with $engine for ${seconds} s (log $log)"
  set +e
  if [ "$engine" = libfuzzer ]; then
    corpus=$work/corpus/$t
    mkdir -p "$corpus"
    before=$(find "$artifacts" -type f | wc -l)
    # shellcheck disable=SC2086  # FUZZ_FLAGS is a list of flags
    "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
      -artifact_prefix="$artifacts/" ${FUZZ_FLAGS:-} "$corpus" "$seeds" >"$log" 2>&1
    rc=$?
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    findings=$(($(find "$artifacts" -type f | wc -l) - before))
  else
    # A rerun resumes from the kept queue ("-i -"); a first run starts from the seeds.
    out=$work/afl/$t
    mkdir -p "$work/afl"
    input=$seeds
    if [ -d "$out/default/queue" ]; then input=-; fi
    ASAN_OPTIONS="$asan_base:symbolize=0" LSAN_OPTIONS="$LSAN_OPTIONS:symbolize=0" \
      UBSAN_OPTIONS="$UBSAN_OPTIONS:symbolize=0" AFL_SKIP_CPUFREQ=1 AFL_NO_UI=1 \
      AFL_I_DONT_CARE_ABOUT_MISSING_CRASHES=1 AFL_NO_AFFINITY=1 AFL_SKIP_BIN_CHECK=0 \
      afl-fuzz -i "$input" -o "$out" -V "$seconds" -m none -t 10000 -- "$bin" >"$log" 2>&1
    rc=$?
    stats=$out/default/fuzzer_stats
    runs=$(sed -n 's/^execs_done *: *//p' "$stats" 2>/dev/null | tail -1)
    rate=$(awk -F: '/^execs_done/{e=$2} /^run_time/{t=$2} END{if (t > 0) printf "%d", e / t}' \
      "$stats" 2>/dev/null)
    findings=0
    for kind in crashes hangs; do
      if [ -d "$out/default/$kind" ]; then
        while IFS= read -r -d '' f; do
          cp -n "$f" "$artifacts/$kind-$(basename "$f" | tr ':,' '__')"
          findings=$((findings + 1))
        done < <(find "$out/default/$kind" -type f -name 'id*' -print0)
      fi
    done
  fi
  set -e
  if ((rc != 0 || findings > 0)); then status=1; fi
  summary+=("$(printf '%-24s %-9s %8s s %12s execs %8s exec/s %3d findings  rc %d' \
    "$t" "$engine" "$seconds" "${runs:-?}" "${rate:-?}" "$findings" "$rc")")
done

echo
printf '%s\n' "${summary[@]}"
if ((status != 0)); then
  echo "fuzz: findings or failures: see <build>/fuzz/artifacts/ and <build>/fuzz/logs/"
fi
exit "$status"
