#!/usr/bin/env bash
# List options (--tasks, --algos) share one parser: an empty list is an error, never "every
# task" or "every learner"; so are empty entries and repeats.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"

empty="the list is empty (leave the option out for its default)"
expect_error "sweep --tasks ''" "--tasks: $empty" \
  "$bin" sweep --grid 'actor_lr=1e-3' --tasks '' --out "$dir/sw"
expect_error "suite --tasks ''" "--tasks: $empty" "$bin" suite --tasks '' --out "$dir/s"
expect_error "suite --algos ''" "--algos: $empty" "$bin" suite --algos '' --out "$dir/s"
expect_error "reproduce --algos ''" "--algos: $empty" "$bin" reproduce --algos '' --out "$dir/r"
expect_error "suite --tasks ','" "--tasks: empty entry" "$bin" suite --tasks ',' --out "$dir/s"
expect_error "suite --algos 'lgvf,'" "--algos: empty entry" "$bin" suite --algos 'lgvf,' --out "$dir/s"
expect_error "reproduce --algos twice" "'lgvf' is listed twice" \
  "$bin" reproduce --algos lgvf,lgvf --out "$dir/r"
for d in sw s r; do [ ! -e "$dir/$d" ] || fail "a refused command left $d behind"; done

finish "lists"
