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
write_tiny_scenario() {  # write_tiny_scenario FILE [max_decisions]: the paper scenario with 2 AUVs, short
  printf 'name = "tiny"\n[time]\nmax_decisions = %s\n[auv]\nstarts_m = [[4.0, 4.0], [4.0, 3.0]]\n' \
    "${2:-30}" >"$1"
}
write_tiny_train_config() {  # write_tiny_train_config FILE: small networks, short warm-up
  printf '[train]\nhidden_sizes = [16, 16]\nbatch_size = 16\nbuffer_size = 5000\nwarmup_steps = 20\ncheckpoint_every = 1\n' >"$1"
}
have_torch() {  # have_torch BIN: whether BIN was built with the learning code (LibTorch)
  local out
  out=$("$1" train --scenario /nonexistent/scenario.toml --seed 0 --out "$dir/.probe" 2>&1)
  ! grep -q "without LibTorch" <<<"$out"
}
finish() {  # finish "suite name"
  if [ "$failures" -ne 0 ]; then echo "$failures failed"; exit 1; fi
  echo "$1: all checks passed"
}
