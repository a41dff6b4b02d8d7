#!/usr/bin/env bash
# The rooms of src/ point only down (docs/development.md#layers): a file of a room includes
# headers of its own room and of rooms below it, never of a room above. Checks every
# #include "room/..." of src/ against the order below; a test of the check itself makes a
# copy of the tree with one upward include and asks that it be found.
set -uo pipefail
. "$(dirname "$0")/common.sh"
root=$(cd "$(dirname "$0")/../.." && pwd)

# Lowest first. Rooms on one line are side by side (neither includes the other).
layers=(
  "core"
  "io"
  "config"
  "sim"
  "env"
  "control"
  "rl"
  "report"
  "eval"
  "cluster"
  "cli"
)
declare -A rank
for i in "${!layers[@]}"; do for room in ${layers[$i]}; do rank[$room]=$i; done; done

check_tree() {  # check_tree SRC_DIR: prints every upward include, returns 1 when there is one
  local src=$1 bad=0 file room target
  while IFS= read -r line; do
    file=${line%%:*}
    room=${file#"$src"/}; room=${room%%/*}
    target=$(sed -E 's/.*#include "([a-z_]+)\/.*/\1/' <<<"$line")
    if [ -z "${rank[$room]+x}" ]; then echo "unknown room '$room' ($file)"; bad=1; continue; fi
    if [ -z "${rank[$target]+x}" ]; then continue; fi  # not a room of src/ (e.g. generated)
    if ((rank[$target] > rank[$room])); then
      echo "${file#"$src"/}: includes $target/ (above $room/)"
      bad=1
    fi
  done < <(grep -rHE '^#include "[a-z_]+/' "$src" --include='*.h' --include='*.cpp')
  return $bad
}

out=$(check_tree "$root/src") || fail "upward includes in src/: $out"

# Every room of src/ has a layer.
for d in "$root"/src/*/; do
  room=$(basename "$d")
  [ -n "${rank[$room]+x}" ] || fail "src/$room/ has no layer in tests/cli/layering_test.sh"
done

# The check finds an upward include.
mkdir -p "$dir/src/config" "$dir/src/sim"
printf '#include "sim/world.h"\n' >"$dir/src/config/bad.h"
printf '#include "config/scenario.h"\n' >"$dir/src/sim/good.h"
out=$(check_tree "$dir/src") && fail "an upward include was not found"
grep -q "config/bad.h: includes sim/" <<<"$out" || fail "the finding does not name the file: $out"

finish "layering"
