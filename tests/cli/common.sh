# Shared by the CLI test scripts: a scratch directory, failure counting and error checks.
dir=$(mktemp -d)
trap '[ -n "${KEEP_TEST_DIR:-}" ] || rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
expect_error() {  # expect_error "what" "stderr substring" cmd...
  local what="$1" needle="$2"; shift 2
  if "$@" >"$dir/out" 2>"$dir/err"; then fail "$what: exit 0"; return; fi
  grep -qF -- "$needle" "$dir/err" || fail "$what: stderr lacks '$needle': $(cat "$dir/err")"
}
finish() {  # finish "suite name"
  if [ "$failures" -ne 0 ]; then echo "$failures failed"; exit 1; fi
  echo "$1: all checks passed"
}
