#!/usr/bin/env bash
# README.md's result tables and docs/results.md are what scripts/update_readme_results.py makes
# of the runs' reports kept in docs/results/; an import cleans a report's provenance (relative
# output folder, the machine in words) and no Markdown under docs/ or the README names a /tmp
# path or a kernel build string.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"
root="$(cd "$(dirname "$0")/../.." && pwd)"
script="$root/scripts/update_readme_results.py"

python3 "$script" render --check 2>"$dir/err" ||
  fail "README.md or docs/results.md is stale: $(cat "$dir/err")"
hits=$(grep -rnE "(^|[^A-Za-z0-9_.-])/tmp/|Linux [0-9]+\.[0-9]+\.[0-9]+-" "$root/README.md" --include='*.md' "$root/docs")
[ -z "$hits" ] || fail "machine paths or kernel strings in the docs: $hits"
[ "$(wc -w <"$root/README.md")" -le 1000 ] || fail "README.md has more than 1,000 words"

# An import into a copy of the tree: the provenance is cleaned, the tables follow the report.
mkdir -p "$dir/tree/docs" "$dir/run/figures"
cp "$root/README.md" "$dir/tree/"
cp -r "$root/docs/results" "$dir/tree/docs/"
python3 - "$root/docs/results/report.json" "$dir/run" <<'PY'
import json, sys, pathlib
report = json.load(open(sys.argv[1]))
report["command"] = "auvtrack reproduce --seeds 3 --out /tmp/somewhere/repro9"
report["machine"] = "Some CPU, 2 cores, 24 GiB, Linux 6.1.0-99-amd64"
report["commit"] = "0123456789ab"
report["algorithms"][0]["system_success"]["mean"] = 0.123456
run = pathlib.Path(sys.argv[2])
(run / "report.json").write_text(json.dumps(report))
(run / "report.md").write_text("# r\n\n- command: `%s`\n- machine: %s\n\n| algorithm |\n|---|\n" %
                               (report["command"], report["machine"]))
PY
AUVTRACK_RESULTS_ROOT="$dir/tree" python3 "$script" import reproduce "$dir/run" >/dev/null ||
  fail "import of a reproduce run"
grep -q -- "--out repro9" "$dir/tree/docs/results/report.json" || fail "the output folder is not relative"
grep -q "/tmp" "$dir/tree/docs/results/report.md" && fail "report.md keeps the /tmp path"
grep -q "Linux 6.1.0" "$dir/tree/docs/results/report.md" && fail "report.md keeps the kernel string"
grep -q "commit 0123456789ab" "$dir/tree/README.md" || fail "the README's provenance lacks the commit"
grep -q "| 0.123 |" "$dir/tree/README.md" || fail "the README's table does not follow the report"
AUVTRACK_RESULTS_ROOT="$dir/tree" python3 "$script" render --check || fail "render --check after import"
echo "edited" >>"$dir/tree/docs/results.md"
AUVTRACK_RESULTS_ROOT="$dir/tree" python3 "$script" render --check 2>/dev/null &&
  fail "render --check accepted an edited docs/results.md"

finish "results docs"
