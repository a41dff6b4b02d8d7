#!/usr/bin/env bash
# End-to-end checks of the planners mpc and mpc-oracle (docs/control.md) through the real
# executable: eval reports where their plans came from, an experiment evaluates them beside the
# other baselines and reports their choices and the normalised success, a bad [mpc] key is
# refused with its name, and the same seed gives the same episode.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"

write_tiny_scenario "$dir/tiny.toml" 30
printf '[mpc]\nsamples = 8\nhorizon_decisions = 10\n' >>"$dir/tiny.toml"

for policy in mpc mpc-oracle; do
  "$bin" eval --policy "$policy" --scenario "$dir/tiny.toml" --episodes 2 --seed 3 >"$dir/$policy.json" ||
    fail "eval --policy $policy"
  python3 - "$dir/$policy.json" <<'PY' || fail "eval --policy $policy: policy_diagnostics"
import json, sys
d = json.load(open(sys.argv[1]))["policy_diagnostics"]
assert d["decisions"] == 60, d
shares = [d[k] for k in ("lgvf_chosen_fraction", "lgvf_current_chosen_fraction",
                         "warm_start_chosen_fraction", "sample_chosen_fraction",
                         "mean_chosen_fraction")]
assert abs(sum(shares) - 1.0) < 1e-9, d
assert abs(d["guidance_chosen_fraction"] - shares[0] - shares[1]) < 1e-12, d
assert d["rollouts_per_decision"] == 8 * 2 + 2 + 3, d  # samples and a mean per round, candidates
PY
  "$bin" simulate --scenario "$dir/tiny.toml" --policy "$policy" --seed 9 --out "$dir/a.csv" >/dev/null ||
    fail "simulate $policy"
  "$bin" simulate --scenario "$dir/tiny.toml" --policy "$policy" --seed 9 --out "$dir/b.csv" >/dev/null ||
    fail "simulate $policy again"
  cmp -s "$dir/a.csv" "$dir/b.csv" || fail "$policy: the same seed gave another episode"
  rm -f "$dir/a.csv" "$dir/b.csv"
done

# An experiment of the baselines: the planners' choices and the normalised success.
"$bin" reproduce --scenario "$dir/tiny.toml" --algos straight,lgvf,mpc,mpc-oracle --seeds 1 \
  --eval-episodes 2 --out "$dir/rp" --plain-progress --no-figures >"$dir/rp.out" 2>&1 ||
  fail "reproduce with the planners: $(tail -3 "$dir/rp.out")"
[ -f "$dir/rp/runs/mpc/policy-diagnostics.json" ] || fail "no policy-diagnostics.json for mpc"
[ -f "$dir/rp/runs/lgvf/policy-diagnostics.json" ] && fail "lgvf has diagnostics it does not report"
grep -q "^## Planner choices" "$dir/rp/report.md" || fail "the report lacks the planner choices"
grep -q "^| mpc-oracle |" "$dir/rp/report.md" || fail "the report lacks mpc-oracle"

printf 'base = "paper"\n[mpc]\nhorizon_decisions = 0\n' >"$dir/bad.toml"
expect_error "mpc horizon 0" "mpc.horizon_decisions" \
  "$bin" eval --policy mpc --scenario "$dir/bad.toml" --episodes 1
printf 'base = "paper"\n[mpc]\ncurrent_forecast = "quadratic"\n' >"$dir/bad.toml"
expect_error "mpc forecast name" "mpc.current_forecast" \
  "$bin" eval --policy mpc --scenario "$dir/bad.toml" --episodes 1
printf 'base = "paper"\n[mpc]\nsample = 4\n' >"$dir/bad.toml"
expect_error "mpc unknown key" "sample" "$bin" eval --policy mpc --scenario "$dir/bad.toml" --episodes 1

finish "planner CLI"
