#!/usr/bin/env bash
# End-to-end checks of `auvtrack suite` through the real executable: two tiny tasks with a tiny
# budget, the reports and figure, resuming after an interruption, and refusals.
set -uo pipefail
bin="$1"
source "$(dirname "$0")/common.sh"

write_tiny_scenario "$dir/calm.toml" 200
# The second task: the same with a strong uniform current.
printf 'name = "drift"\n[time]\nmax_decisions = 200\n[auv]\nstarts_m = [[4.0, 4.0], [4.0, 3.0]]\n[current]\nbackground_mps = [0.05, 0.0]\n' \
  >"$dir/drift.toml"
tasks="$dir/calm.toml,$dir/drift.toml"

# Refusals, each before any work and without leaving a directory behind.
expect_error "unknown task" "no-such-task" "$bin" suite --tasks paper,no-such-task --algos lgvf --out "$dir/n1"
expect_error "task twice" "'paper' is listed twice" "$bin" suite --tasks paper,paper --algos lgvf --out "$dir/n2"
expect_error "empty task" "empty entry" "$bin" suite --tasks paper,,strong-currents --algos lgvf --out "$dir/n3"
expect_error "unknown algo" "unknown algorithm 'foo'" "$bin" suite --algos lgvf,foo --out "$dir/n4"
expect_error "baseline variant" "unknown algorithm 'lgvf-no-guidance'" "$bin" suite --algos lgvf-no-guidance --out "$dir/n6"
expect_error "bad budget" "budget" "$bin" suite --budget paper --algos lgvf --out "$dir/n5"
expect_error "no out" "--out" "$bin" suite --algos lgvf
expect_error "evaluations by episodes" "counts episodes" "$bin" suite --budget full --train-evaluations 5 --algos lgvf --out "$dir/n7"
expect_error "export format" "'csv' is not a format" "$bin" suite --algos lgvf --export csv "$dir/x.csv" --out "$dir/n8"
expect_error "export arity" "--export" "$bin" suite --algos lgvf --out "$dir/n9" --export marl-eval
for n in n1 n2 n3 n4 n5 n6 n7 n8 n9; do [ -e "$dir/$n" ] && fail "$n left a directory"; done

if ! have_torch "$bin"; then
  expect_error "no torch" "without LibTorch" "$bin" suite --tasks "$tasks" --out "$dir/nt"
  [ -e "$dir/nt" ] && fail "the refused suite left a directory"
  algos=lgvf
else
  write_tiny_train_config "$dir/train.toml"
  printf 'rollout_steps = 30\nminibatches = 2\nppo_epochs = 2\n' >>"$dir/train.toml"
  algos=mappo,mappo-no-guidance,lgvf
fi
common=(--tasks "$tasks" --algos "$algos" --config "${dir}/train.toml" --eval-episodes 2
  --total-steps 90 --plain-progress)
[ -e "$dir/train.toml" ] || common=(--tasks "$tasks" --algos lgvf --eval-episodes 2 --plain-progress)
common+=(--seeds)

"$bin" suite "${common[@]}" 1 --out "$dir/s" >"$dir/s.out" 2>"$dir/s.err" ||
  fail "suite exit: $(tail -5 "$dir/s.err")"
for f in suite-plan.json suite.json suite.md tasks/calm/report.json tasks/drift/report.md \
  tasks/calm/runs/lgvf/eval.csv tasks/drift/runs/lgvf/eval.csv; do
  [ -s "$dir/s/$f" ] || fail "missing $f"
done
if command -v gnuplot >/dev/null; then
  for ext in png svg gp; do
    [ -s "$dir/s/figures/suite_success.$ext" ] || fail "missing figure .$ext"
    [ -s "$dir/s/figures/performance_profile.$ext" ] || fail "missing performance profile .$ext"
    if [ "$algos" != lgvf ]; then
      [ -s "$dir/s/figures/sample_efficiency.$ext" ] || fail "missing sample efficiency .$ext"
    fi
  done
fi
# The floor and the reference of the normalised scores are always evaluated.
python3 - "$dir/s/suite.json" "$algos,straight,mpc-oracle" <<'PY' || fail "suite.json content"
import json, sys
s = json.load(open(sys.argv[1]))
algos = sys.argv[2].split(",")
assert s["algorithms"] == algos, s["algorithms"]
agg = s["aggregates"]
assert agg["floor"] == "straight" and agg["reference"] == "mpc-oracle", agg
for measure in ("system_success", "mean_per_auv_success"):
    m = agg["measures"][measure]
    if not m["tasks"]:
        continue
    assert [p["name"] for p in m["policies"]] == algos, m["policies"]
    for p in m["policies"]:
        for key in ("iqm", "mean", "median", "optimality_gap"):
            e = p[key]
            assert e["ci95"][0] <= e["value"] + 1e-12 and e["value"] <= e["ci95"][1] + 1e-12, (p["name"], key, e)
        assert p["runs"] == len(m["tasks"]), p
    ref = next(p for p in m["policies"] if p["name"] == "mpc-oracle")
    assert abs(ref["mean"]["value"] - 1.0) < 1e-9, ref
    poi = m["probability_of_improvement"]
    assert poi["over"] == "lgvf", poi
    assert [l["name"] for l in poi["learners"]] == [a for a in algos if a.startswith("mappo")], poi
    prof = m["performance_profile"]
    assert len(prof["policies"]) == len(algos)
    assert all(len(p["fraction"]) == len(prof["thresholds"]) for p in prof["policies"])
learners = [a for a in algos if a.startswith("mappo")]
for t in s["tasks"]:
    for a in t["algorithms"]:
        if a["name"] in learners:
            c = a["sample_efficiency"]
            assert len(c["decisions"]) == 10 and c["decisions"] == sorted(c["decisions"]), c["decisions"]
            assert c["seeds"] == [1] * 10, c
assert [t["name"] for t in s["tasks"]] == ["calm", "drift"]
for t in s["tasks"]:
    assert [a["name"] for a in t["algorithms"]] == algos
    for a in t["algorithms"]:
        for key in ("system_success", "mean_per_auv_success"):
            m = a[key]
            assert 0.0 <= m["mean"] <= 1.0 and m["ci95"][0] <= m["mean"] <= m["ci95"][1], m
        assert a["episodes_per_seed"] == 2
PY
grep -q '^## Aggregates over tasks' "$dir/s/suite.md" || fail "suite.md lacks the aggregates"
grep -q 'train_evaluations' "$dir/s/suite-plan.json" || fail "suite-plan.json lacks train_evaluations"
if [ "$algos" != lgvf ]; then
  # The ablation variant trains the same config with only the guidance observation off.
  grep -q '^guidance_observation = "off"' "$dir/s/tasks/calm/configs/mappo-no-guidance.toml" ||
    fail "the -no-guidance config keeps the guidance observation"
  diff <(grep -v '^guidance_observation' "$dir/s/tasks/calm/configs/mappo.toml") \
    <(grep -v '^guidance_observation' "$dir/s/tasks/calm/configs/mappo-no-guidance.toml") >/dev/null ||
    fail "the -no-guidance config differs in more than the guidance observation"
  grep -q '^| mappo-no-guidance |' "$dir/s/tasks/calm/report.md" || fail "report.md lacks the variant"
  # The ablation table: one row per task and learner, both variants and the best classical law.
  ablation="$(dirname "$0")/../../scripts/guidance_ablation.py"
  python3 "$ablation" "$dir/s" >"$dir/ablation.md" || fail "guidance_ablation.py exit"
  for task in calm drift; do
    grep -Eq "^\| $task \| mappo \| [0-9.]+ \[[0-9., ]+\] \| [0-9.]+ \[[0-9., ]+\] \| .* \| lgvf [0-9.]+ " \
      "$dir/ablation.md" || fail "ablation table lacks the $task row: $(cat "$dir/ablation.md")"
  done
  python3 "$ablation" "$dir/n1" >/dev/null 2>"$dir/ablation.err" && fail "guidance_ablation.py accepted a non-suite"
  grep -q "not a finished suite" "$dir/ablation.err" || fail "guidance_ablation.py error: $(cat "$dir/ablation.err")"
fi
grep -q '^## System success' "$dir/s/suite.md" || fail "suite.md lacks the system table"
grep -q '^| calm |' "$dir/s/suite.md" || fail "suite.md lacks the calm row"
grep -q '^| drift |' "$dir/s/suite.md" || fail "suite.md lacks the drift row"
grep -q 'System success' "$dir/s.out" || fail "summary not printed"

# A rerun does no work again and gives the same numbers.
sums() { md5sum "$dir"/s/tasks/*/runs/*/eval.csv | awk '{print $1}'; }
before=$(sums)
cp "$dir/s/suite.json" "$dir/suite1.json"
"$bin" suite "${common[@]}" 1 --out "$dir/s" >/dev/null 2>"$dir/s2.err" || fail "rerun exit"
[ "$before" = "$(sums)" ] || fail "rerun changed evaluations"
grep -q "training runs" "$dir/s2.err" && fail "rerun trained again"
cmp -s <(grep -v '"date"' "$dir/suite1.json") <(grep -v '"date"' "$dir/s/suite.json") ||
  fail "rerun changed suite.json"
expect_error "other plan" "seeds = 1, not 2" "$bin" suite "${common[@]}" 2 --out "$dir/s"

if [ "$algos" != lgvf ]; then
  # The best evaluated actors added to the finished suite (nothing is trained again), and the
  # marl-eval export.
  "$bin" suite "${common[@]}" 1 --out "$dir/s" --best-actor-episodes 4 --export marl-eval "$dir/marl.json" \
    >/dev/null 2>"$dir/s3.err" || fail "best-actor rerun exit: $(tail -3 "$dir/s3.err")"
  [ "$before" = "$(sums)" ] || fail "the best-actor rerun changed the last actors' evaluations"
  [ -s "$dir/s/tasks/calm/runs/mappo-seed1/eval-best.csv" ] || fail "no eval-best.csv"
  grep -q '^| mappo@best |' "$dir/s/tasks/calm/report.md" || fail "report.md lacks mappo@best"
  grep -q 'mappo@best' "$dir/s/suite.md" || fail "suite.md lacks mappo@best"
  python3 - "$dir/marl.json" "$dir/s/suite.json" <<'PY' || fail "marl-eval export layout"
import json, sys
e = json.load(open(sys.argv[1]))
s = json.load(open(sys.argv[2]))
assert "mappo@best" in s["algorithms"] and s["best_actor_episodes"] == 4, s["algorithms"]
assert list(e) == ["auvtrack"], list(e)
assert sorted(e["auvtrack"]) == ["calm", "drift"]
for task in e["auvtrack"].values():
    assert sorted(task) == sorted(["mappo", "mappo-no-guidance", "lgvf", "straight", "mpc-oracle"]), sorted(task)
    run = task["mappo"]["run_1"]
    steps = [k for k in run if k.startswith("step_")]
    assert steps == [f"step_{k}" for k in range(10)], steps
    counts = [run[k]["step_count"] for k in steps]
    assert counts == sorted(counts) and counts[0] > 0, counts
    for k in steps:
        assert len(run[k]["mean_per_auv_success"]) == 1 and len(run[k]["system_success"]) == 1
    assert len(run["absolute_metrics"]["mean_per_auv_success"]) == 4  # the best actor's episodes
    assert all(0 <= v <= 1 for v in run["absolute_metrics"]["system_success"])
    lgvf = task["lgvf"]["run_0"]
    assert list(lgvf) == ["absolute_metrics", "step_0"] or sorted(lgvf) == ["absolute_metrics", "step_0"], list(lgvf)
    assert lgvf["step_0"]["step_count"] == 0 and len(lgvf["step_0"]["system_success"]) == 2
    assert len(lgvf["absolute_metrics"]["system_success"]) == 2
PY
fi

if have_torch "$bin"; then
  # SIGTERM during training: the runs of both tasks checkpoint, the command exits 0, and the
  # rerun resumes them and finishes the suite.
  long=(--tasks "$tasks" --algos mappo --seeds 1 --config "$dir/train.toml" --eval-episodes 2
    --total-steps 30000 --plain-progress --no-figures)
  "$bin" suite "${long[@]}" --out "$dir/r" >/dev/null 2>"$dir/r.err" &
  pid=$!
  for _ in $(seq 1 150); do
    [ -s "$dir/r/tasks/calm/runs/mappo-seed1/checkpoint.pt" ] &&
      [ -s "$dir/r/tasks/drift/runs/mappo-seed1/checkpoint.pt" ] && break
    sleep 0.2
  done
  expect_error "concurrent" "another \`auvtrack suite\` is working" "$bin" suite "${long[@]}" --out "$dir/r"
  kill -TERM "$pid"
  wait "$pid"
  rc=$?
  [ "$rc" -eq 0 ] || fail "SIGTERM exit code $rc"
  grep -q "interrupted" "$dir/r.err" || fail "SIGTERM message: $(tail -2 "$dir/r.err")"
  [ -e "$dir/r/suite.json" ] && fail "interrupted suite wrote a report"
  "$bin" suite "${long[@]}" --out "$dir/r" >/dev/null 2>"$dir/r2.err" ||
    fail "resume exit: $(tail -3 "$dir/r2.err")"
  grep -q -- "--resume" "$dir/r/tasks/calm/logs/mappo-seed1.log" || fail "the rerun did not resume"
  [ -s "$dir/r/suite.json" ] || fail "resumed suite has no report"
fi

finish "suite CLI"
