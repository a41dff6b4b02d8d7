#!/usr/bin/env bash
# `auvtrack report --html DIR` through the real executable: reproduce writes report.html, the
# command regenerates it from the folder's files alone, and refuses what is not a results folder.
# (The page in a real browser: tests/report/browser/run.sh.)
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"

expect_error "no --html" "--html" "$bin" report
expect_error "absent folder" "$dir/absent: not a folder" "$bin" report --html "$dir/absent"
mkdir "$dir/empty"
expect_error "not results" "not a results folder" "$bin" report --html "$dir/empty"
[ -e "$dir/empty/report.html" ] && fail "a refused folder got a report.html"

write_tiny_scenario "$dir/tiny.toml" 40
"$bin" reproduce --scenario "$dir/tiny.toml" --algos lgvf --eval-episodes 3 --no-figures \
  --plain-progress --out "$dir/r" >"$dir/r.out" 2>"$dir/r.err" || fail "reproduce: $(tail -3 "$dir/r.err")"
[ -s "$dir/r/report.html" ] || fail "reproduce wrote no report.html"
for f in replays/replays.json replays/episode0.csv; do
  [ -s "$dir/r/runs/lgvf/$f" ] || fail "missing runs/lgvf/$f"
done
cp "$dir/r/report.html" "$dir/first.html"
rm "$dir/r/report.html"
"$bin" report --html "$dir/r" >"$dir/out" 2>"$dir/err" || fail "report --html: $(cat "$dir/err")"
grep -q "wrote $dir/r/report.html" "$dir/out" || fail "report --html does not say what it wrote"
cmp -s "$dir/first.html" "$dir/r/report.html" || fail "the regenerated page differs from reproduce's"
# A broken report.json is named, and the page there is left as it was.
echo "{" >"$dir/r/report.json"
expect_error "broken report.json" "report.json: not JSON" "$bin" report --html "$dir/r"
cmp -s "$dir/first.html" "$dir/r/report.html" || fail "a failed regeneration changed report.html"
ls "$dir/r" | grep -q "tmp" && fail "a temporary file was left: $(ls "$dir/r")"
finish "report --html"
