#!/usr/bin/env bash
# Every registered learner, policy and suite task reaches the CLI's choices and lists and the
# generated docs: the registries (docs/reference/registry.md) are the one place each is declared.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"
root="$(dirname "$0")/../.."

"$bin" registry >"$dir/registry.md" || fail "registry exit"
cmp -s "$dir/registry.md" "$root/docs/reference/registry.md" ||
  fail "docs/reference/registry.md is not \`auvtrack registry\`'s output (regenerate it)"

# The names of a section of the registry's Markdown: the first column's `name`s.
names_of() {  # names_of "## heading prefix"
  awk -v h="$1" 'index($0, h) == 1 {on = 1; next} /^## / {on = 0} on && /^\| `/ {
    split($0, c, "`"); print c[2] }' "$dir/registry.md"
}
learners=$(names_of "## Learners")
policies=$(names_of "## Built-in policies")
tasks=$(names_of "## Suite tasks")
[ "$(wc -w <<<"$learners")" -ge 4 ] || fail "registry lists too few learners: $learners"
[ "$(wc -w <<<"$policies")" -ge 4 ] || fail "registry lists too few policies: $policies"
[ "$(wc -w <<<"$tasks")" -ge 8 ] || fail "registry lists too few tasks: $tasks"

"$bin" train --help >"$dir/train" 2>&1
"$bin" eval --help >"$dir/eval" 2>&1
"$bin" simulate --help >"$dir/simulate" 2>&1
"$bin" suite --help >"$dir/suite" 2>&1
"$bin" reproduce --help >"$dir/reproduce" 2>&1
"$bin" scenarios >"$dir/scenarios"
for l in $learners; do
  grep -qw -- "$l" "$dir/train" || fail "train --help lacks learner $l"
  grep -qw -- "$l" "$dir/suite" || fail "suite --help lacks learner $l"
  grep -qw -- "$l" "$dir/reproduce" || fail "reproduce --help lacks learner $l"
  grep -q "| \`$l\` |" "$root/docs/reference/train-keys.md" ||
    grep -qw -- "$l" "$root/docs/reference/train-keys.md" || fail "train-keys.md lacks learner $l"
done
for p in $policies; do
  grep -qw -- "$p" "$dir/eval" || fail "eval --help lacks policy $p"
  grep -qw -- "$p" "$dir/simulate" || fail "simulate --help lacks policy $p"
done
for t in $tasks; do
  grep -qE "^$t +suite " "$dir/scenarios" || fail "scenarios does not mark $t as a suite task"
done
# Only the registered tasks are marked.
[ "$(grep -cE '^[a-z0-9-]+ +suite ' "$dir/scenarios")" -eq "$(wc -w <<<"$tasks")" ] ||
  fail "scenarios marks a preset that is not a registered task"
# The experiment baselines run in reproduce/suite by default: each is a registered policy.
for b in $(awk -F'|' '/^\| `/ && $3 ~ /yes/ {gsub(/[ `]/, "", $2); print $2}' "$dir/registry.md"); do
  grep -qw -- "$b" "$dir/suite" || fail "suite --help lacks baseline $b"
done

# A registered learner trains through the CLI's choice (a refusal names the choices).
expect_error "unknown learner" "masac" "$bin" train --algo no-such-learner --out "$dir/r"

finish "registry"
