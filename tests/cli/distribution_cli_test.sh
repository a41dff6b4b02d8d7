#!/usr/bin/env bash
# End-to-end checks of scenario distributions through the real executable (docs/distributions.md):
# `instance` writes the drawn instance byte-identically and `simulate` replays its episode, eval
# reports the split, the instances and the generalization gap, and transfer evaluation of a
# trained run works where the observation layout matches and names the difference where not.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"

"$bin" scenarios >"$dir/list" || fail "scenarios exit"
grep -q "^paper-random " "$dir/list" || fail "scenarios lacks paper-random"

# instance: the same arguments give the same bytes; the instance replays its episode exactly
"$bin" instance --scenario paper-random --seed 17 --out "$dir/i1.toml" >"$dir/seed.txt" || fail "instance exit"
[ "$(cat "$dir/seed.txt")" = "17" ] || fail "instance prints the episode seed: $(cat "$dir/seed.txt")"
"$bin" instance --scenario paper-random --seed 17 --out "$dir/i2.toml" >/dev/null || fail "instance again"
cmp -s "$dir/i1.toml" "$dir/i2.toml" || fail "instance is not byte-identical for the same arguments"
grep -q "uniform" "$dir/i1.toml" && fail "the instance still holds a distribution"
"$bin" instance --scenario paper-random --seed 17 --split train --out "$dir/i3.toml" >/dev/null || fail "instance train"
cmp -s "$dir/i1.toml" "$dir/i3.toml" && fail "train and test instances of one seed are the same"
"$bin" simulate --scenario paper-random --policy lgvf --seed 17 --out "$dir/d.csv" >"$dir/d.json" || fail "simulate the distribution"
"$bin" simulate --scenario "$dir/i1.toml" --policy lgvf --seed 17 --out "$dir/f.csv" >"$dir/f.json" || fail "simulate the instance"
cmp -s "$dir/d.csv" "$dir/f.csv" || fail "the instance file does not replay the distribution's episode"
# episode k of `eval --seed S`
"$bin" instance --scenario paper-random --eval-seed 1000 --episode 2 --out "$dir/e2.toml" >"$dir/e2.seed" || fail "instance --eval-seed"
"$bin" eval --policy lgvf --scenario "$dir/e2.toml" --episodes 1 --seed "$(cat "$dir/e2.seed")" >/dev/null || fail "eval the instance"
# Episode seeds are 64-bit: episode 28 of `eval --seed 2026` has one above 2^63, which
# simulate must take to replay it.
"$bin" instance --scenario paper-random --eval-seed 2026 --episode 28 --out "$dir/e28.toml" >"$dir/e28.seed" ||
  fail "instance --episode 28"
[ "$(cat "$dir/e28.seed")" = "15336409678948739952" ] || fail "episode 28's seed: $(cat "$dir/e28.seed")"
"$bin" simulate --scenario "$dir/e28.toml" --policy lgvf --seed "$(cat "$dir/e28.seed")" >/dev/null ||
  fail "simulate refuses an episode seed above 2^63"
"$bin" instance --scenario paper-random --seed 18446744073709551615 --out "$dir/emax.toml" >/dev/null ||
  fail "instance refuses the largest episode seed"
expect_error "simulate seed past 2^64" "--seed" "$bin" simulate --policy lgvf --seed 18446744073709551616
expect_error "instance without a seed" "--seed" "$bin" instance --scenario paper-random --out "$dir/x.toml"
expect_error "instance --episode without --eval-seed" "--eval-seed" "$bin" instance --scenario paper-random --episode 2 --out "$dir/x.toml"
expect_error "instance bad split" "--split" "$bin" instance --scenario paper-random --seed 1 --split validation --out "$dir/x.toml"
expect_error "instance over a file" "exists" "$bin" instance --scenario paper-random --seed 1 --out "$dir/i1.toml"
[ -e "$dir/x.toml" ] && fail "instance left a file behind after an error"

# eval on a distribution: split, instances and the generalization gap
"$bin" eval --policy lgvf --scenario paper-random --episodes 6 --seed 5 >"$dir/g.json" || fail "eval paper-random"
for key in '"split":"test"' '"distinct_instances":6' '"generalization"' '"gap"' '"train"' \
  '"varies":[' 'target.speed_mps: uniform [0.005, 0.02]' 'random.vortices: count int [1, 4]'; do
  grep -qF "$key" "$dir/g.json" || fail "eval JSON lacks $key: $(cat "$dir/g.json")"
done
"$bin" eval --policy lgvf --scenario paper-random --episodes 2 --seed 5 --split train >"$dir/t.json" || fail "eval --split train"
grep -qF '"split":"train"' "$dir/t.json" || fail "eval --split train JSON"
"$bin" eval --policy lgvf --scenario paper --episodes 2 --seed 5 >"$dir/p.json" || fail "eval paper"
grep -qF '"distinct_instances":1' "$dir/p.json" || fail "a fixed scenario is one instance"
grep -qF '"generalization"' "$dir/p.json" && fail "a fixed scenario has no generalization block"

# an experiment on a distribution reports the generalization gap from eval.csv and eval-train.csv
"$bin" reproduce --scenario paper-random --algos lgvf --seeds 1 --eval-episodes 2 --out "$dir/rp" \
  --plain-progress >"$dir/rp.out" 2>&1 || fail "reproduce on paper-random: $(tail -3 "$dir/rp.out")"
[ -f "$dir/rp/runs/lgvf/eval-train.csv" ] || fail "reproduce wrote no eval-train.csv"
grep -q "^## Generalization" "$dir/rp/report.md" || fail "reproduce report lacks the generalization table"
grep -q '"generalization"' "$dir/rp/report.json" || fail "reproduce report.json lacks generalization"
grep -q "uniform" "$dir/rp/scenario.toml" || fail "the experiment's scenario.toml lost its distribution"

# errors in a distribution file name the file, the line and the key
printf '[auv]\nstarts_m = [[16.0, 16.0]]\nspeed_mps = { uniform = [-1.0, 1.0] }\n' >"$dir/bad.toml"
expect_error "support outside the range" "bad.toml:3:13: auv.speed_mps: uniform [-1, 1] leaves the key's allowed range" \
  "$bin" simulate --scenario "$dir/bad.toml" --policy lgvf --seed 1

if have_torch "$bin"; then
  write_tiny_train_config "$dir/train.toml"
  printf 'base = "paper"\nname = "tiny-random"\n[time]\nmax_decisions = 30\n[target]\nheading_rad = { uniform = [2.0, 3.5] }\n[observation]\nnearest_obstacles = 2\n' >"$dir/tiny-random.toml"
  "$bin" train --algo masac --scenario "$dir/tiny-random.toml" --config "$dir/train.toml" --seed 3 \
    --out "$dir/run" --episodes 2 >"$dir/train.out" 2>"$dir/train.err" || fail "train on a distribution: $(cat "$dir/train.err")"
  grep -q "uniform" "$dir/run/config.toml" || fail "the run's config.toml lost its distribution"
  "$bin" eval --run "$dir/run" --episodes 2 --seed 5 >"$dir/r.json" || fail "eval --run on its test split"
  grep -qF '"generalization"' "$dir/r.json" || fail "eval --run of a distribution lacks the generalization gap"
  # transfer: any scenario with three AUVs and the same sensing, obstacles seen as the 2 nearest
  "$bin" eval --run "$dir/run" --scenario obstacle-field --episodes 1 --seed 5 >"$dir/x.json" || fail "transfer to obstacle-field"
  grep -qF '"trained_on":"tiny-random"' "$dir/x.json" || fail "transfer JSON lacks trained_on"
  "$bin" eval --run "$dir/run" --scenario paper-random --episodes 1 --seed 5 >/dev/null || fail "transfer to paper-random"
  expect_error "transfer to five AUVs" "AUVs: 3 in the run, 5 in 'five-auvs'" \
    "$bin" eval --run "$dir/run" --scenario five-auvs --episodes 1 --seed 5
  expect_error "transfer to range-only sonar" "the sensing modes differ" \
    "$bin" eval --run "$dir/run" --scenario range-only-sonar --episodes 1 --seed 5
fi

finish "distribution CLI"
