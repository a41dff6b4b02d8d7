#!/usr/bin/env bash
# End-to-end checks of `auvtrack train` and `auvtrack eval` through the real executable.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"

if ! have_torch "$bin"; then
  echo "built without LibTorch: train and eval --run must refuse clearly"
  expect_error "train" "without LibTorch" "$bin" train --seed 1 --out "$dir/r"
  expect_error "eval --run" "without LibTorch" "$bin" eval --run "$dir/r"
  [ -e "$dir/r" ] && fail "the refused training left a directory"
  finish "train CLI (no torch)"
  exit 0
fi

if ! "$bin" train --help >/dev/null 2>&1; then fail "train --help"; fi
write_tiny_scenario "$dir/tiny.toml"
write_tiny_train_config "$dir/train.toml"
echo "threads = 1" >>"$dir/train.toml"

# A short run writes its files; eval reads them.
"$bin" train --algo masac --scenario "$dir/tiny.toml" --config "$dir/train.toml" --seed 3 \
  --out "$dir/run" --episodes 2 >"$dir/train.out" 2>"$dir/train.err" || fail "train exit: $(cat "$dir/train.err")"
for f in config.toml metrics.csv checkpoint.pt policy.pt; do
  [ -f "$dir/run/$f" ] || fail "run lacks $f"
done
[ "$(wc -l <"$dir/run/metrics.csv")" -eq 3 ] || fail "metrics.csv should have a header and 2 rows"
grep -q '^seed = 3$' "$dir/run/config.toml" || fail "config.toml lacks the seed"
grep -q '^\[scenario\]' "$dir/run/config.toml" || fail "config.toml lacks [scenario]"
"$bin" eval --run "$dir/run" --episodes 3 --seed 5 --trajectory "$dir/ev.csv" >"$dir/eval.json" || fail "eval exit"
for key in '"episodes":3' '"per_auv_success"' '"ci95"' '"system_success"' '"collisions"' '"formation_error"'; do
  grep -qF "$key" "$dir/eval.json" || fail "eval JSON lacks $key"
done
[ "$(head -1 "$dir/ev.csv")" = "step,t,vehicle,x,y,heading" ] || fail "eval trajectory header"
"$bin" eval --run "$dir/run" --episodes 3 --seed 5 >"$dir/eval2.json"
cmp -s <(grep -o '"per_auv_success".*' "$dir/eval.json") <(grep -o '"per_auv_success".*' "$dir/eval2.json") \
  || fail "eval is not deterministic"

# Resume continues to a larger budget.
"$bin" train --resume "$dir/run" --episodes 3 >/dev/null 2>&1 || fail "resume exit"
[ "$(wc -l <"$dir/run/metrics.csv")" -eq 4 ] || fail "resume should add one row"

# Evaluation during training, with MATD3: the flags become the run's [train] keys.
"$bin" train --algo matd3 --scenario "$dir/tiny.toml" --config "$dir/train.toml" --seed 3 \
  --out "$dir/ev" --episodes 2 --eval-every 10 --eval-episodes 2 --eval-seed 9 \
  >/dev/null 2>"$dir/ev.err" || fail "train with evaluations: $(cat "$dir/ev.err")"
for f in evaluations.csv best_policy.pt; do [ -f "$dir/ev/$f" ] || fail "run lacks $f"; done
grep -q '^decisions,wall_s,success_auv0' "$dir/ev/evaluations.csv" || fail "evaluations.csv header"
for key in 'eval_every = 10' 'eval_episodes = 2' 'eval_seed = 9' 'algorithm = "matd3"'; do
  grep -qF "$key" "$dir/ev/config.toml" || fail "config.toml lacks $key"
done
# eval --best: the best evaluated actor (best_policy.pt), not the last one; refused where
# there is none.
"$bin" eval --run "$dir/ev" --best --episodes 2 --seed 9 >"$dir/best.json" || fail "eval --best"
"$bin" eval --run "$dir/ev" --episodes 2 --seed 9 >"$dir/last.json" || fail "eval of the last actor"
grep -qF '"policy_file":"best_policy.pt"' "$dir/best.json" || fail "eval --best JSON: $(cat "$dir/best.json")"
grep -qF '"policy_file":"policy.pt"' "$dir/last.json" || fail "eval JSON lacks policy_file"
[ "$(grep -o '"return":{[^}]*}' "$dir/best.json")" != "$(grep -o '"return":{[^}]*}' "$dir/last.json")" ] ||
  fail "eval --best evaluated the last actor"
expect_error "best without evaluations" "has no best_policy.pt" "$bin" eval --run "$dir/run" --best
expect_error "best of a built-in policy" "--best applies to --run" "$bin" eval --policy lgvf --best
expect_error "stop without eval" "train.stop_at_success: needs evaluations" \
  "$bin" train --scenario "$dir/tiny.toml" --seed 1 --out "$dir/x" --stop-at-success 0.5
expect_error "stop above 1" "train.stop_at_success: must be in [0, 1]" \
  "$bin" train --scenario "$dir/tiny.toml" --seed 1 --out "$dir/x" --eval-every 5 --stop-at-success 2
expect_error "eval episodes 0" "--eval-episodes" \
  "$bin" train --scenario "$dir/tiny.toml" --seed 1 --out "$dir/x" --eval-every 5 --eval-episodes 0

# SIGINT: checkpoint, message, exit 0.
cat >"$dir/long.toml" <<'TOML'
[train]
hidden_sizes = [16, 16]
batch_size = 16
buffer_size = 100000
warmup_steps = 20
checkpoint_every = 1000
threads = 1
TOML
"$bin" train --scenario "$dir/tiny.toml" --config "$dir/long.toml" --seed 1 --out "$dir/sig" \
  --episodes 100000 >/dev/null 2>"$dir/sig.err" &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$dir/sig/metrics.csv" ] && [ "$(wc -l <"$dir/sig/metrics.csv")" -ge 3 ] && break
  sleep 0.1
done
kill -INT "$pid"
wait "$pid"; rc=$?
[ "$rc" -eq 0 ] || fail "SIGINT exit code $rc"
grep -q "interrupted" "$dir/sig.err" || fail "SIGINT message missing: $(tail -2 "$dir/sig.err")"
[ -f "$dir/sig/checkpoint.pt" ] || fail "SIGINT left no checkpoint"
expect_error "resume below progress" "has already trained" "$bin" train --resume "$dir/sig" --total-steps 1
# Wherever the signal came, the episode in progress was played to its end, so the checkpoint
# lies on an episode boundary and the resumed run is the uninterrupted one (metrics apart from
# timing).
logged=$(($(wc -l <"$dir/sig/metrics.csv") - 1))
"$bin" train --resume "$dir/sig" --episodes $((logged + 1)) >/dev/null 2>&1 || fail "resume after SIGINT"
"$bin" train --scenario "$dir/tiny.toml" --config "$dir/long.toml" --seed 1 --out "$dir/sig-straight" \
  --episodes $((logged + 1)) >/dev/null 2>&1 || fail "straight run"
untimed() { python3 -c 'import csv,sys
rows = list(csv.DictReader(open(sys.argv[1])))
print([{k: v for k, v in r.items() if k not in ("steps_per_s", "wall_s")} for r in rows])' "$1"; }
[ "$(untimed "$dir/sig/metrics.csv")" = "$(untimed "$dir/sig-straight/metrics.csv")" ] ||
  fail "the run resumed after SIGINT differs from the uninterrupted run"

# Errors.
expect_error "out exists" "already holds a run" "$bin" train --scenario "$dir/tiny.toml" --config "$dir/train.toml" --seed 3 --out "$dir/run"
expect_error "resume + seed" "--seed cannot be combined" "$bin" train --resume "$dir/run" --seed 4
expect_error "missing out" "--out" "$bin" train --scenario paper --seed 1
expect_error "missing seed" "--seed" "$bin" train --scenario paper --out "$dir/x"
expect_error "bad algo" "algo" "$bin" train --algo ppo --scenario paper --seed 1 --out "$dir/x"
printf '[train]\ngamma = 1.5\n' >"$dir/bad.toml"
expect_error "bad config" "train.gamma" "$bin" train --config "$dir/bad.toml" --seed 1 --out "$dir/x"
[ -e "$dir/x" ] && fail "a failed train left a run directory"
expect_error "resume nowhere" "does not exist" "$bin" train --resume "$dir/nowhere"
expect_error "eval nowhere" "does not exist" "$bin" eval --run "$dir/nowhere"
expect_error "eval both" "exactly one" "$bin" eval --run "$dir/run" --policy lgvf
expect_error "eval neither" "exactly one" "$bin" eval
printf 'garbage' >"$dir/run/policy.pt"
expect_error "eval corrupt policy" "corrupt or truncated" "$bin" eval --run "$dir/run"
"$bin" eval --policy lgvf --scenario paper --episodes 2 >"$dir/lgvf.json" || fail "eval lgvf"
grep -qF '"policy":"lgvf"' "$dir/lgvf.json" || fail "eval lgvf JSON"

finish "train CLI"
