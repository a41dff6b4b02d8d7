#!/usr/bin/env bash
# The command-line rules every subcommand shares, through the real executable: whole-number
# options are read strictly (digits only, in range, the message names option, range and
# value), and an existing output is replaced only with --force.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"

seed_range="must be an integer in [0, 9223372036854775807]"
int_max=2147483647
int64_max=9223372036854775807

# Seeds: no sign, no wrapping, no empty value. A run's seeds fit a TOML integer (< 2^63); an
# episode seed (simulate, instance) is any 64-bit value, as `instance --episode` prints them.
episode_range="must be an integer in [0, 18446744073709551615]"
expect_error "seed -1" "--seed: $episode_range (got '-1')" "$bin" simulate --policy random --seed -1
expect_error "seed 2^64" "--seed: $episode_range (got '18446744073709551616')" \
  "$bin" simulate --policy random --seed 18446744073709551616
"$bin" simulate --policy random --seed 9223372036854775808 >/dev/null ||
  fail "simulate refuses the episode seed 2^63"
expect_error "eval seed 2^63" "--seed: $seed_range (got '9223372036854775808')" \
  "$bin" eval --policy lgvf --seed 9223372036854775808
expect_error "empty seed" "--seed: $episode_range (got '')" "$bin" simulate --policy random --seed ""
expect_error "seed 1e3" "--seed: $episode_range (got '1e3')" "$bin" simulate --policy random --seed 1e3
expect_error "eval seed" "--seed: $seed_range (got '-5')" "$bin" eval --policy lgvf --seed -5
expect_error "train seed" "--seed: $seed_range (got '-1')" "$bin" train --seed -1 --out "$dir/t"
expect_error "plot seed" "--seed: $seed_range (got '-1')" \
  "$bin" plot trajectory --policy lgvf --seed -1 --out "$dir/p.png"
expect_error "reproduce eval-seed" "--eval-seed: $seed_range (got '9223372036854775808')" \
  "$bin" reproduce --algos lgvf --eval-seed 9223372036854775808 --out "$dir/r"

# Counts: the range in the message is the option's own, never a 309-digit number.
expect_error "eval episodes 0" "--episodes: must be an integer in [1, $int_max] (got '0')" \
  "$bin" eval --policy lgvf --episodes 0
# train's flags of [train] keys take the key's own range (docs/reference/train-keys.md).
expect_error "train episodes 0" "--episodes: must be an integer in [1, 1000000000] (got '0')" \
  "$bin" train --seed 1 --episodes 0 --out "$dir/t"
expect_error "train total-steps" \
  "--total-steps: must be an integer in [0, 1000000000000000] (got '99999999999999999999')" \
  "$bin" train --seed 1 --total-steps 99999999999999999999 --out "$dir/t"
expect_error "reproduce total-steps" "--total-steps: must be an integer in [1, $int64_max] (got '-3')" \
  "$bin" reproduce --algos lgvf --total-steps -3 --out "$dir/r"
expect_error "reproduce seeds" "--seeds: must be an integer in [1, 100] (got '101')" \
  "$bin" reproduce --algos lgvf --seeds 101 --out "$dir/r"
expect_error "reproduce jobs" "--jobs: must be an integer in [1, 64] (got '0')" \
  "$bin" reproduce --algos lgvf --jobs 0 --out "$dir/r"
expect_error "reproduce eval-episodes" "--eval-episodes: must be an integer in [1, 100000] (got '2.5')" \
  "$bin" reproduce --algos lgvf --eval-episodes 2.5 --out "$dir/r"
expect_error "field grid" "--grid: must be an integer in [2, 4001] (got '100000')" \
  "$bin" field --grid 100000 --out "$dir/f.csv"
expect_error "plot field grid" "--grid: must be an integer in [2, 4001] (got '4002')" \
  "$bin" plot field --grid 4002 --out "$dir/f.png"
expect_error "plot curves window" "--window: must be an integer in [1, $int_max] (got '0')" \
  "$bin" plot curves --from "$dir" --window 0 --out "$dir/c.png"
expect_error "render frame-every" "--frame-every: must be an integer in [0, $int_max] (got '-1')" \
  "$bin" render --policy lgvf --frame-every -1 --out "$dir/r.gif"
expect_error "field time" "--time: must be a finite number of seconds >= 0 (got 'nan')" \
  "$bin" field --grid 3 --time nan --out "$dir/f.csv"
for f in t r f.csv f.png p.png c.png r.gif; do [ -e "$dir/$f" ] && fail "a refused command left $f"; done

# Leading zeros are decimal: seed 010 is seed 10, not octal 8.
"$bin" simulate --policy random --seed 010 >"$dir/s010.json" || fail "simulate --seed 010"
"$bin" simulate --policy random --seed 10 >"$dir/s10.json" || fail "simulate --seed 10"
cmp -s "$dir/s010.json" "$dir/s10.json" || fail "--seed 010 is not seed 10"

# Outputs: an existing file is refused without --force and left as it was.
for cmd in "field --grid 3 --out" "simulate --policy straight --seed 1 --out" \
  "eval --policy lgvf --episodes 1 --trajectory"; do
  echo "keep" >"$dir/existing"
  # shellcheck disable=SC2086
  expect_error "$cmd existing" "'$dir/existing' already exists (pass --force to replace it)" \
    "$bin" $cmd "$dir/existing"
  [ "$(cat "$dir/existing")" = "keep" ] || fail "$cmd changed the existing file"
  # shellcheck disable=SC2086
  "$bin" $cmd "$dir/existing" --force >/dev/null || fail "$cmd --force"
  [ "$(cat "$dir/existing")" != "keep" ] || fail "$cmd --force did not replace the file"
done
for cmd in "plot field" "plot trajectory --policy lgvf" "plot success --report $dir/none.json" \
  "plot curves --from $dir"; do
  echo "keep" >"$dir/existing.png"
  # shellcheck disable=SC2086
  expect_error "$cmd existing" "already exists (pass --force to replace it)" \
    "$bin" $cmd --out "$dir/existing.png"
  [ "$(cat "$dir/existing.png")" = "keep" ] || fail "$cmd changed the existing file"
done
echo "keep" >"$dir/existing.gif"
expect_error "render existing" "already exists (pass --force to replace it)" \
  "$bin" render --policy lgvf --out "$dir/existing.gif"

# The version is the project's (CMake's PROJECT_VERSION).
version=$(sed -n 's/^project(auvtrack VERSION \([0-9.]*\).*/\1/p' "$(dirname "$0")/../../CMakeLists.txt")
[ "$("$bin" --version)" = "auvtrack $version" ] || fail "--version: $("$bin" --version), not $version"

finish "options CLI"
