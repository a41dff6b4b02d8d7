#!/usr/bin/env bash
# End-to-end checks of `auvtrack sweep` through the real executable: a tiny grid of two MAPPO
# points on one task, the reports and best.toml (which `auvtrack train` takes), resuming, a
# random search, and refusals.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"

write_tiny_scenario "$dir/calm.toml" 30
write_tiny_train_config "$dir/train.toml"
printf 'algorithm = "mappo"\nrollout_steps = 30\nminibatches = 2\nppo_epochs = 2\n' >>"$dir/train.toml"
base=(--config "$dir/train.toml" --tasks "$dir/calm.toml" --eval-episodes 2 --total-steps 90
  --plain-progress)

# Refusals, each before any work and without leaving a directory behind.
expect_error "no points" "give the points to sweep" "$bin" sweep "${base[@]}" --out "$dir/n1"
expect_error "grid and random" "--grid and --random cannot be combined" "$bin" sweep "${base[@]}" \
  --grid 'ppo_lr=1e-3' --random 'ppo_lr=uniform:1e-4:1e-3' --samples 2 --out "$dir/n2"
expect_error "samples without random" "--samples applies to --random" "$bin" sweep "${base[@]}" \
  --grid 'ppo_lr=1e-3' --samples 2 --out "$dir/n3"
expect_error "random without samples" "--random needs --samples" "$bin" sweep "${base[@]}" \
  --random 'ppo_lr=uniform:1e-4:1e-3' --out "$dir/n4"
expect_error "unknown key" "--grid ppo_lrr: not a [train] key (did you mean 'ppo_lr'?)" \
  "$bin" sweep "${base[@]}" --grid 'ppo_lrr=1e-3' --out "$dir/n5"
expect_error "not TOML" "--grid ppo_lr: 'abc' is not a TOML value" "$bin" sweep "${base[@]}" \
  --grid 'ppo_lr=abc' --out "$dir/n6"
expect_error "out of range" "--grid point p01 (ppo_lr = 2): train.ppo_lr: must be in (0, 1]" \
  "$bin" sweep "${base[@]}" --grid 'ppo_lr=1e-3,2' --out "$dir/n7"
expect_error "no =" "expected KEY=V1,V2,..." "$bin" sweep "${base[@]}" --grid 'ppo_lr' --out "$dir/n8"
expect_error "key twice" "--grid ppo_lr: the key is given twice" "$bin" sweep "${base[@]}" \
  --grid 'ppo_lr=1e-3' --grid 'ppo_lr=3e-4' --out "$dir/n9"
expect_error "LO > HI" "LO 0.1 > HI 0.01" "$bin" sweep "${base[@]}" \
  --random 'ppo_lr=uniform:0.1:0.01' --samples 2 --out "$dir/n10"
expect_error "run length" "cannot be swept" "$bin" sweep "${base[@]}" --grid 'total_steps=10,20' \
  --out "$dir/n11"
for n in n1 n2 n3 n4 n5 n6 n7 n8 n9 n10 n11; do [ -e "$dir/$n" ] && fail "$n left a directory"; done

if ! have_torch "$bin"; then
  expect_error "no torch" "without LibTorch" "$bin" sweep "${base[@]}" --grid 'ppo_lr=1e-3' \
    --out "$dir/nt"
  [ -e "$dir/nt" ] && fail "the refused sweep left a directory"
  finish "sweep CLI"
  exit 0
fi

grid=(--grid 'ppo_lr=1e-3,3e-4' --seeds 1)
"$bin" sweep "${base[@]}" "${grid[@]}" --out "$dir/s" >"$dir/s.out" 2>"$dir/s.err" ||
  fail "sweep exit: $(tail -5 "$dir/s.err")"
for f in sweep-plan.json sweep.json sweep.md best.toml points/p00/config.toml points/p01/config.toml \
  points/p00/tasks/calm/plan.json points/p00/tasks/calm/report.json \
  points/p01/tasks/calm/report.md points/p01/tasks/calm/runs/mappo-seed1/eval.csv; do
  [ -s "$dir/s/$f" ] || fail "missing $f"
done
if command -v gnuplot >/dev/null; then
  for ext in png svg gp; do [ -s "$dir/s/figures/sweep_success.$ext" ] || fail "missing figure .$ext"; done
fi
python3 - "$dir/s" <<'PY' || fail "sweep.json content"
import json, sys
out = sys.argv[1]
s = json.load(open(out + "/sweep.json"))
assert s["search"] == "grid" and s["tasks"] == ["calm"], s
ids = [p["id"] for p in s["points"]]
assert ids == ["p00", "p01"], ids
assert [p["overrides"] for p in s["points"]] == [{"ppo_lr": 0.001}, {"ppo_lr": 0.0003}]
assert sorted(s["ranking"]) == ids and s["best"] == s["ranking"][0]
for p in s["points"]:
    assert p["algorithm"] == "mappo"
    assert len(p["tasks"]) == 1
    m = p["tasks"][0]["system_success"]
    assert 0.0 <= m["mean"] <= 1.0 and m["ci95"][0] <= m["mean"] <= m["ci95"][1], m
    assert p["mean_system_success"] == m["mean"]
    plan = json.load(open(f"{out}/points/{p['id']}/tasks/calm/plan.json"))
    assert plan["config"] == f"{out}/points/{p['id']}/config.toml", plan["config"]
    assert plan["algorithms"] == ["mappo"]
best = s["best"]
# best.toml: comment lines, then the best point's config.toml.
text = open(out + "/best.toml").read()
body = "".join(l for l in text.splitlines(True) if not l.startswith("#"))
assert body == open(f"{out}/points/{best}/config.toml").read()
PY
grep -q '^## Ranking' "$dir/s/sweep.md" || fail "sweep.md lacks the ranking"
grep -q '^| 1 | p0' "$dir/s/sweep.md" || fail "sweep.md lacks the first rank"
grep -qF -- "auvtrack train --config $dir/s/best.toml" "$dir/s/sweep.md" ||
  fail "sweep.md lacks how to use best.toml"
grep -q 'ppo_lr = ' "$dir/s.out" || fail "ranking not printed"

# best.toml is a train config: `auvtrack train` takes it and trains the best point's learner.
"$bin" train --config "$dir/s/best.toml" --scenario "$dir/calm.toml" --seed 1 --total-steps 60 \
  --plain-progress --out "$dir/best-run" >/dev/null 2>"$dir/train.err" ||
  fail "train with best.toml: $(tail -3 "$dir/train.err")"
best_lr=$(grep '^ppo_lr' "$dir/s/best.toml")
grep -q '^algorithm = "mappo"' "$dir/best-run/config.toml" || fail "best run is not mappo"
grep -qF "$best_lr" "$dir/best-run/config.toml" || fail "best run lacks $best_lr"

# A rerun does no work again and gives the same results.
sums() { md5sum "$dir"/s/points/*/tasks/*/runs/*/eval.csv | awk '{print $1}'; }
before=$(sums)
cp "$dir/s/sweep.json" "$dir/sweep1.json"
"$bin" sweep "${base[@]}" "${grid[@]}" --out "$dir/s" >/dev/null 2>"$dir/s2.err" ||
  fail "rerun exit: $(tail -3 "$dir/s2.err")"
[ "$before" = "$(sums)" ] || fail "rerun changed evaluations"
grep -q "training runs" "$dir/s2.err" && fail "rerun trained again"
cmp -s <(grep -v '"date"' "$dir/sweep1.json") <(grep -v '"date"' "$dir/s/sweep.json") ||
  fail "rerun changed sweep.json"
# A lost evaluation is redone, with the same numbers.
rm "$dir/s/points/p01/tasks/calm/runs/mappo-seed1/eval.csv" "$dir/s/sweep.json"
"$bin" sweep "${base[@]}" "${grid[@]}" --out "$dir/s" >/dev/null 2>"$dir/s3.err" ||
  fail "re-evaluation exit: $(tail -3 "$dir/s3.err")"
cmp -s <(grep -v '"date"' "$dir/sweep1.json") <(grep -v '"date"' "$dir/s/sweep.json") ||
  fail "re-evaluation changed sweep.json"
expect_error "other points" "holds an experiment with points" "$bin" sweep "${base[@]}" \
  --grid 'ppo_lr=1e-3,1e-4' --seeds 1 --out "$dir/s"
expect_error "other seeds" "seeds = 1, not 2" "$bin" sweep "${base[@]}" \
  --grid 'ppo_lr=1e-3,3e-4' --seeds 2 --out "$dir/s"

# A random search: the points drawn from the seed, recorded in the plan.
random=(--random 'ppo_lr=loguniform:1e-4:1e-3' --random 'ppo_epochs=int:1:2' --samples 2
  --seeds 1 --no-figures)
"$bin" sweep "${base[@]}" "${random[@]}" --search-seed 5 --out "$dir/r" >/dev/null 2>"$dir/r.err" ||
  fail "random sweep exit: $(tail -3 "$dir/r.err")"
python3 - "$dir/r/sweep.json" <<'PY' || fail "random sweep.json content"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["search"] == "random" and s["samples"] == 2 and s["search_seed"] == 5, s
for p in s["points"]:
    o = p["overrides"]
    assert 1e-4 <= o["ppo_lr"] <= 1e-3 and o["ppo_epochs"] in (1, 2), o
PY
[ -e "$dir/r/figures" ] && fail "--no-figures drew figures"
# The rerun draws the same points (the plan compares them: doubles round-trip exactly).
cp "$dir/r/sweep.json" "$dir/random1.json"
"$bin" sweep "${base[@]}" "${random[@]}" --search-seed 5 --out "$dir/r" >/dev/null 2>"$dir/r2.err" ||
  fail "random rerun exit: $(tail -3 "$dir/r2.err")"
cmp -s <(grep -v '"date"' "$dir/random1.json") <(grep -v '"date"' "$dir/r/sweep.json") ||
  fail "random rerun changed sweep.json"
expect_error "other search seed" "holds an experiment with points" "$bin" sweep "${base[@]}" \
  "${random[@]}" --search-seed 6 --out "$dir/r"

# SIGTERM during training: the runs of both points checkpoint, the command exits 0, and the
# rerun resumes them and finishes the sweep.
long=(--config "$dir/train.toml" --tasks "$dir/calm.toml" --eval-episodes 2 --total-steps 30000
  --plain-progress --no-figures "${grid[@]}")
"$bin" sweep "${long[@]}" --out "$dir/i" >/dev/null 2>"$dir/i.err" &
pid=$!
for _ in $(seq 1 150); do
  [ -s "$dir/i/points/p00/tasks/calm/runs/mappo-seed1/checkpoint.pt" ] &&
    [ -s "$dir/i/points/p01/tasks/calm/runs/mappo-seed1/checkpoint.pt" ] && break
  sleep 0.2
done
expect_error "concurrent" "another \`auvtrack sweep\` is working" "$bin" sweep "${long[@]}" --out "$dir/i"
kill -TERM "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 0 ] || fail "SIGTERM exit code $rc"
grep -q "interrupted" "$dir/i.err" || fail "SIGTERM message: $(tail -2 "$dir/i.err")"
[ -e "$dir/i/sweep.json" ] && fail "interrupted sweep wrote a report"
"$bin" sweep "${long[@]}" --out "$dir/i" >/dev/null 2>"$dir/i2.err" ||
  fail "resume exit: $(tail -3 "$dir/i2.err")"
grep -q -- "--resume" "$dir/i/points/p01/tasks/calm/logs/mappo-seed1.log" ||
  fail "the rerun did not resume"
[ -s "$dir/i/sweep.json" ] && [ -s "$dir/i/best.toml" ] || fail "resumed sweep has no report"

finish "sweep CLI"
