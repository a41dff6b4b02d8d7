#!/usr/bin/env bash
# End-to-end checks of `auvtrack reproduce` through the real executable: a whole tiny
# experiment, resuming (finished work is skipped, interrupted work continues) and refusals.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"

if ! have_torch "$bin"; then
  echo "built without LibTorch: only the lgvf part of reproduce can run"
  expect_error "no torch" "without LibTorch" "$bin" reproduce --algos masac --out "$dir/nt"
  [ -e "$dir/nt" ] && fail "the refused experiment left a directory"
  write_tiny_scenario "$dir/tiny.toml" 40
  "$bin" reproduce --scenario "$dir/tiny.toml" --algos lgvf --eval-episodes 2 --no-figures \
    --plain-progress --out "$dir/l" >/dev/null 2>"$dir/l.err" || fail "lgvf only: $(tail -2 "$dir/l.err")"
  [ "$(wc -l <"$dir/l/runs/lgvf/eval.csv")" -eq 3 ] || fail "lgvf eval.csv: header + 2 episodes"
  grep -q '^| lgvf | 1 |' "$dir/l/report.md" || fail "lgvf report row"
  finish "reproduce CLI (no torch)"
  exit 0
fi
write_tiny_scenario "$dir/tiny.toml" 40
write_tiny_train_config "$dir/train.toml"
printf 'rollout_steps = 40\nminibatches = 2\nppo_epochs = 2\n' >>"$dir/train.toml"
base=(--scenario "$dir/tiny.toml" --config "$dir/train.toml" --eval-episodes 3 --plain-progress)
common=("${base[@]}" --algos masac,mappo,lgvf --seeds 2)

# A whole experiment.
"$bin" reproduce "${common[@]}" --total-steps 120 --out "$dir/x" >"$dir/x.out" 2>"$dir/x.err" ||
  fail "reproduce exit: $(tail -5 "$dir/x.err")"
for f in plan.json scenario.toml configs/masac.toml configs/mappo.toml report.json report.md \
  runs/lgvf/eval.csv runs/lgvf/trajectory.csv; do
  [ -s "$dir/x/$f" ] || fail "missing $f"
done
for run in masac-seed1 masac-seed2 mappo-seed1 mappo-seed2; do
  for f in trained.json eval.csv trajectory.csv policy.pt metrics.csv; do
    [ -s "$dir/x/runs/$run/$f" ] || fail "$run lacks $f"
  done
  [ "$(wc -l <"$dir/x/runs/$run/eval.csv")" -eq 4 ] || fail "$run eval.csv: header + 3 episodes"
  grep -q '^total_steps = 120$' "$dir/x/runs/$run/config.toml" || fail "$run budget not 120 steps"
done
grep -q '^threads = 1$' "$dir/x/configs/masac.toml" || fail "runs should use one thread each"
grep -q '^eval_every = 0$' "$dir/x/configs/masac.toml" || fail "reproduce evaluates during training by default"
# The best evaluated actor needs evaluations during training: refused on these runs, by name.
expect_error "best actor without evaluations" "no best_policy.pt to re-evaluate" \
  "$bin" reproduce "${common[@]}" --total-steps 120 --best-actor-episodes 2 --out "$dir/x"
[ -e "$dir/x/runs/masac-seed1/eval-best.csv" ] && fail "a refused best-actor evaluation left a file"
# With evaluations during training: eval_every = 120 / 4 and the best actors beside the last.
"$bin" reproduce "${base[@]}" --algos masac,lgvf --seeds 1 --total-steps 120 --train-evaluations 4 \
  --best-actor-episodes 6 --no-figures --out "$dir/b" >/dev/null 2>"$dir/b.err" ||
  fail "reproduce with best actors exit: $(tail -5 "$dir/b.err")"
grep -q '^eval_every = 30$' "$dir/b/configs/masac.toml" || fail "--train-evaluations 4 of 120 decisions"
[ "$(wc -l <"$dir/b/runs/masac-seed1/evaluations.csv")" -eq 5 ] || fail "4 evaluations during training"
[ "$(wc -l <"$dir/b/runs/masac-seed1/eval-best.csv")" -eq 7 ] || fail "eval-best.csv: header + 6 episodes"
grep -q '"train_evaluations": 4' "$dir/b/plan.json" || fail "plan.json lacks train_evaluations"
python3 - "$dir/b/report.json" <<'PY' || fail "report.json best actor"
import json, sys
r = json.load(open(sys.argv[1]))
names = [a["name"] for a in r["algorithms"]]
assert names == ["masac", "masac@best", "lgvf"], names
best = r["algorithms"][1]
assert best["episodes_per_seed"] == 6 and best["actor"] == "best", best
curve = r["algorithms"][0]["sample_efficiency"]
assert curve["decisions"] == [30, 60, 90, 120], curve["decisions"]
assert r["policies"] == names and r["best_actor_episodes"] == 6
PY
grep -q '^| masac@best |' "$dir/b/report.md" || fail "report.md lacks masac@best"
python3 - "$dir/x/report.json" <<'PY' || fail "report.json content"
import json, sys
r = json.load(open(sys.argv[1]))
names = [a["name"] for a in r["algorithms"]]
assert names == ["masac", "mappo", "lgvf"], names
for a in r["algorithms"]:
    assert len(a["per_auv_success"]) == 2
    for s in a["per_auv_success"] + [a["system_success"]]:
        assert 0.0 <= s["mean"] <= 1.0 and s["ci95"][0] <= s["mean"] <= s["ci95"][1], s
        assert "iqm" in s
assert r["algorithms"][0]["seeds"] == [1, 2] and r["algorithms"][2]["seeds"] == [0]
assert r["eval_episodes"] == 3 and "machine" in r and "date" in r and "command" in r
assert len(r["runs"]) == 5
PY
grep -q '^| masac | 2 |' "$dir/x/report.md" || fail "report.md lacks the masac row"
grep -q '^| lgvf | 1 |' "$dir/x/report.md" || fail "report.md lacks the lgvf row"
if command -v gnuplot >/dev/null; then
  for fig in fig2_field fig3_trajectory fig4_curves fig5_success; do
    for ext in png svg gp; do [ -s "$dir/x/figures/$fig.$ext" ] || fail "missing figure $fig.$ext"; done
  done
fi

# Rerunning does no work again: same metrics, same evaluations, same numbers.
md5() { md5sum "$dir"/x/runs/*/metrics.csv "$dir"/x/runs/*/eval.csv | awk '{print $1}'; }
before=$(md5)
cp "$dir/x/report.json" "$dir/report1.json"
"$bin" reproduce "${common[@]}" --total-steps 120 --out "$dir/x" >/dev/null 2>"$dir/x2.err" ||
  fail "rerun exit: $(tail -3 "$dir/x2.err")"
[ "$before" = "$(md5)" ] || fail "rerun changed finished runs"
grep -q "training runs" "$dir/x2.err" && fail "rerun trained again"
cmp -s <(grep -v '"date"' "$dir/report1.json") <(grep -v '"date"' "$dir/x/report.json") ||
  fail "rerun changed the report"
# A lost evaluation is redone alone, identically.
rm "$dir/x/runs/masac-seed2/eval.csv"
"$bin" reproduce "${common[@]}" --total-steps 120 --out "$dir/x" --no-figures >/dev/null 2>&1 ||
  fail "re-evaluation exit"
[ "$before" = "$(md5)" ] || fail "re-evaluation differs"
# A damaged file of a run is named with what is wrong with it.
marker="$dir/x/runs/masac-seed1/trained.json"
cp "$marker" "$dir/trained.json.bak"
printf '{"env_steps": ' >"$marker"
expect_error "corrupt trained.json" "$marker: not a training marker" \
  "$bin" reproduce "${common[@]}" --total-steps 120 --out "$dir/x" --no-figures
cp "$dir/trained.json.bak" "$marker"

# Refusals, each before any work and without leaving a directory behind.
expect_error "other plan" "seeds = 2, not 3" "$bin" reproduce "${base[@]}" --algos masac,mappo,lgvf \
  --seeds 3 --total-steps 120 --out "$dir/x"
mkdir -p "$dir/other" && touch "$dir/other/file"
expect_error "foreign dir" "not a reproduce directory" "$bin" reproduce --algos lgvf --out "$dir/other"
expect_error "unknown algo" "unknown algorithm 'foo'" "$bin" reproduce --algos masac,foo --out "$dir/n1"
expect_error "twice" "'lgvf' is listed twice" "$bin" reproduce --algos lgvf,lgvf --out "$dir/n2"
expect_error "empty algo" "empty entry" "$bin" reproduce --algos masac,,lgvf --out "$dir/n3"
expect_error "bad scenario" "no-such-scenario" "$bin" reproduce --scenario no-such-scenario --out "$dir/n4"
expect_error "bad budget" "budget" "$bin" reproduce --budget huge --out "$dir/n5"
expect_error "bad config" "no-such-config" "$bin" reproduce --config no-such-config --out "$dir/n6"
expect_error "no out" "--out" "$bin" reproduce --algos lgvf
AUVTRACK_GNUPLOT=/nonexistent/gnuplot expect_error "no gnuplot" "gnuplot-nox" \
  "$bin" reproduce --algos lgvf --eval-episodes 1 --out "$dir/n7"
for n in n1 n2 n3 n4 n5 n6 n7; do [ -e "$dir/$n" ] && fail "$n left a directory"; done

# SIGTERM: the running trainings checkpoint, the command says how to resume and exits 0;
# the rerun finishes the experiment.
# (a budget far beyond the first checkpoints, so that a loaded machine still signals mid-run)
"$bin" reproduce "${base[@]}" --algos masac --seeds 2 --total-steps 12000 --no-figures --out "$dir/s" \
  >"$dir/s.out" 2>"$dir/s.err" &
pid=$!
for _ in $(seq 1 100); do
  [ -s "$dir/s/runs/masac-seed1/checkpoint.pt" ] && [ -s "$dir/s/runs/masac-seed2/checkpoint.pt" ] && break
  sleep 0.2
done
expect_error "concurrent" "another \`auvtrack reproduce\` is working" "$bin" reproduce "${base[@]}" \
  --algos masac --seeds 2 --total-steps 12000 --no-figures --out "$dir/s"
kill -TERM "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 0 ] || fail "SIGTERM exit code $rc"
grep -q "interrupted" "$dir/s.err" || fail "SIGTERM message: $(tail -2 "$dir/s.err")"
[ -e "$dir/s/runs/masac-seed1/trained.json" ] && fail "interrupted run marked trained"
[ -e "$dir/s/report.json" ] && fail "interrupted experiment wrote a report"
"$bin" reproduce "${base[@]}" --algos masac --seeds 2 --total-steps 12000 --no-figures --out "$dir/s" \
  >/dev/null 2>"$dir/s2.err" || fail "resume exit: $(tail -3 "$dir/s2.err")"
grep -q -- "--resume" "$dir/s/logs/masac-seed1.log" || fail "the rerun did not resume seed 1"
grep -q "finished after .* 12000 env steps" "$dir/s/logs/masac-seed1.log" ||
  fail "resumed run did not reach its budget: $(tail -2 "$dir/s/logs/masac-seed1.log")"
[ -s "$dir/s/report.json" ] || fail "resumed experiment has no report"

# SIGKILL: the command runs no cleanup, yet its trainings end with it (they are never left
# training a run folder that a rerun would train again).
"$bin" reproduce "${base[@]}" --algos masac --seeds 1 --total-steps 100000 --no-figures \
  --out "$dir/k" >/dev/null 2>&1 &
pid=$!
children=""
for _ in $(seq 1 100); do
  children=$(pgrep -P "$pid")
  [ -n "$children" ] && break
  sleep 0.1
done
[ -n "$children" ] || fail "reproduce started no training"
kill -KILL "$pid"
wait "$pid" 2>/dev/null
running() { local s; s=$(ps -o stat= -p "$1" 2>/dev/null); [ -n "$s" ] && [ "${s:0:1}" != Z ]; }
left="$children"
for _ in $(seq 1 100); do  # a correctness wait: at most 10 s
  left=""
  for c in $children; do running "$c" && left="$left $c"; done
  [ -z "$left" ] && break
  sleep 0.1
done
if [ -n "$left" ]; then
  fail "training outlived its SIGKILLed reproduce:$left"
  # shellcheck disable=SC2086
  kill -KILL $left
fi

finish "reproduce CLI"
