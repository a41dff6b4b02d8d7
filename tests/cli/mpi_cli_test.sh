#!/usr/bin/env bash
# The MPI launcher end to end on this machine (docs/cluster.md): `mpirun -n 3 auvtrack
# reproduce --launcher mpi` gives the files and report of the same experiment run locally; a
# worker rank killed mid-run has its training run again elsewhere and changes nothing; an MPI
# run whose whole job was stopped resumes; launcher options are refused where they do not
# apply. Usage: mpi_cli_test.sh AUVTRACK_BIN
set -uo pipefail
bin=$(realpath "$1")
source "$(dirname "$0")/common.sh"

if ! have_torch "$bin"; then
  echo "built without LibTorch: the MPI launcher's training runs cannot be checked"
  exit 0
fi
if ! command -v mpirun >/dev/null || ! "$bin" reproduce --help | grep -q -- --launcher; then
  echo "no mpirun: skipped"
  exit 0
fi
# Root may run Open MPI only when it says so; three ranks on fewer cores need --oversubscribe.
# Under --enable-recovery (a dead rank does not end the job) Open MPI 4.1's mpirun exits 0
# whatever the ranks return, so exit statuses are checked without it.
plain_mpi=(mpirun --oversubscribe)
if [ "$(id -u)" -eq 0 ]; then plain_mpi+=(--allow-run-as-root); fi
mpi=("${plain_mpi[@]}" --enable-recovery)
# Under AddressSanitizer (scripts/sanitize.sh), leaks of Open MPI's unloaded plugins are matched
# to its libraries (sanitizers/lsan.supp) only with full stacks.
if [ -n "${ASAN_OPTIONS:-}" ]; then export ASAN_OPTIONS="$ASAN_OPTIONS:fast_unwind_on_malloc=0"; fi

cd "$dir" || exit 1
write_tiny_scenario tiny.toml 40
write_tiny_train_config train.toml
printf 'rollout_steps = 40\nminibatches = 2\nppo_epochs = 2\n' >>train.toml
common=(reproduce --scenario "$dir/tiny.toml" --config "$dir/train.toml" --eval-episodes 3
  --plain-progress --no-figures)

# Whether two experiment directories hold the same results: every run's eval.csv and
# trajectory.csv byte for byte, metrics.csv without its timing columns, the report's numbers.
same_results() {  # same_results DIR_A DIR_B
  python3 - "$1" "$2" <<'EOF'
import csv, json, pathlib, sys
a, b = map(pathlib.Path, sys.argv[1:])
timing = {"steps_per_s", "wall_s"}
def table(p):
    rows = list(csv.DictReader(open(p)))
    return [{k: v for k, v in r.items() if k not in timing} for r in rows]
runs = sorted(p.name for p in (a / "runs").iterdir())
assert runs == sorted(p.name for p in (b / "runs").iterdir()), "different runs"
for r in runs:
    for f in ("eval.csv", "trajectory.csv"):
        assert (a / "runs" / r / f).read_bytes() == (b / "runs" / r / f).read_bytes(), f"{r}/{f}"
    if (a / "runs" / r / "metrics.csv").exists():
        assert table(a / "runs" / r / "metrics.csv") == table(b / "runs" / r / "metrics.csv"), \
            f"{r}/metrics.csv"
ra, rb = (json.load(open(d / "report.json")) for d in (a, b))
assert ra["algorithms"] == rb["algorithms"], "report algorithms differ"
EOF
}
# The PID of rank R of the mpirun job MPIRUN_PID (ranks are mpirun's children on localhost).
rank_pid() {  # rank_pid MPIRUN_PID R
  local p
  for p in $(pgrep -P "$1"); do
    if tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=$2"; then
      echo "$p"
      return
    fi
  done
}

# 1. Three ranks against a local run: same files, same report.
run=("${common[@]}" --algos masac,mappo,lgvf --seeds 2 --total-steps 200)
"$bin" "${run[@]}" --out local >local.out 2>local.err || fail "local run: $(tail -3 local.err)"
"${plain_mpi[@]}" -n 3 "$bin" "${run[@]}" --launcher mpi --out ranks >ranks.out 2>ranks.err ||
  fail "mpi run: $(tail -5 ranks.err)"
same_results local ranks || fail "mpi run differs from the local run"
grep -q "rank 2: " ranks.err || fail "no per-rank summary: $(tail -8 ranks.err)"
grep -q '^# .*\[rank [12]\] auvtrack train' ranks/logs/*.log || fail "no job ran on a worker rank"

# 1b. A distribution on three ranks: every rank draws the instances the local run draws (the
# training's episodes and the evaluation's, the physics rule of current_weaker_than_auv
# included), so the files are the same; the three evaluation episodes differ.
printf 'name = "tiny-random"\n[time]\nmax_decisions = 40\n[auv]\nstarts_m = [[4.0, 4.0], [4.0, 3.0]]\n[target]\nheading_rad = { uniform = [0.0, 6.28] }\n[current]\nbackground_mps = [{ uniform = [0.0, 0.2] }, 0.0]\n[random]\ncurrent_weaker_than_auv = true\n' >tiny-random.toml
drun=(reproduce --scenario "$dir/tiny-random.toml" --config "$dir/train.toml" --eval-episodes 3
  --plain-progress --no-figures --algos mappo,lgvf --seeds 2 --total-steps 200)
"$bin" "${drun[@]}" --out dlocal >/dev/null 2>dlocal.err || fail "local distribution run: $(tail -3 dlocal.err)"
"${plain_mpi[@]}" -n 3 "$bin" "${drun[@]}" --launcher mpi --out dranks >/dev/null 2>dranks.err ||
  fail "mpi distribution run: $(tail -5 dranks.err)"
same_results dlocal dranks || fail "the mpi run draws other instances than the local run"
[ "$(cut -d, -f3 dranks/runs/lgvf/eval.csv | tail -n +2 | sort -u | wc -l)" -eq 3 ] ||
  fail "the three evaluation episodes are not three different instances"

# 2. A worker killed mid-run: its job runs again elsewhere; the results do not change.
long=("${common[@]}" --algos masac --seeds 3 --total-steps 2000)
"$bin" "${long[@]}" --out clean >/dev/null 2>clean.err || fail "clean run: $(tail -3 clean.err)"
"${mpi[@]}" -n 3 "$bin" "${long[@]}" --launcher mpi --rank-timeout 3 --out killed \
  >killed.out 2>killed.err &
job=$!
sleep 1
launcher_pid=$(pgrep -n -x mpirun)
# Killed once its training has a checkpoint, so that the run handed out again resumes.
victim_log=""
for _ in $(seq 240); do
  victim_log=$(grep -ls '\[rank 2\] auvtrack train' killed/logs/*.log | head -1)
  [ -n "$victim_log" ] && [ -f "killed/runs/$(basename "$victim_log" .log)/checkpoint.pt" ] && break
  sleep 0.25
done
victim=$(rank_pid "$launcher_pid" 2)
if [ -n "$victim" ]; then kill -KILL "$victim"; else fail "rank 2 not found"; fi
wait "$job"
grep -q '\] auvtrack train --plain-progress --resume' "$victim_log" ||
  fail "the lost run did not resume from its checkpoint: $(grep '^#' "$victim_log")"
[ -f killed/report.json ] || fail "run with a killed rank: no report: $(tail -5 killed.err)"
grep -q "lost with rank 2" killed.err || fail "the lost job is not reported: $(tail -8 killed.err)"
grep -q "rank 2: .*(rank lost)" killed.err || fail "rank 2 not reported lost"
same_results clean killed || fail "the run with a killed rank differs from the clean run"

# 3. The whole MPI job stopped (SIGTERM to mpirun, which passes it to every rank), then the same
# command again: it resumes and ends with the clean run's results. The trainings are long
# enough (several seconds each, one per rank) that the stop reaches them in flight: with the
# 2000 decisions above a training can end before the signal has travelled through mpirun.
stop=("${common[@]}" --algos masac --seeds 2 --total-steps 10000)
"$bin" "${stop[@]}" --out stop-clean >/dev/null 2>stop-clean.err ||
  fail "clean run to stop: $(tail -3 stop-clean.err)"
"${mpi[@]}" -n 2 "$bin" "${stop[@]}" --launcher mpi --out stopped >/dev/null 2>stopped.err &
job=$!
# Stopped once the first training has a checkpoint, long before the experiment ends: the
# trainings in flight finish their episode and checkpoint.
for _ in $(seq 600); do
  [ -f stopped/runs/masac-seed1/checkpoint.pt ] && break
  sleep 0.1
done
kill -TERM "$(pgrep -n -x mpirun)"
wait "$job"
[ -f stopped/report.json ] && fail "the stopped run wrote a report"
"${plain_mpi[@]}" -n 2 "$bin" "${stop[@]}" --launcher mpi --out stopped >/dev/null 2>resumed.err ||
  fail "resume: $(tail -5 resumed.err)"
grep -q '\] auvtrack train --plain-progress --resume' stopped/logs/*.log ||
  fail "no stopped training resumed: $(grep -h '^#' stopped/logs/*.log)"
same_results stop-clean stopped || fail "the resumed MPI run differs from the clean run"

# 4. A sweep on two ranks ranks its points as the local sweep does.
sweep=(sweep --config "$dir/train.toml" --grid 'algorithm="mappo"' --grid 'ppo_lr=1e-3,3e-4'
  --tasks "$dir/tiny.toml" --seeds 1 --total-steps 200 --eval-episodes 3 --plain-progress
  --no-figures)
"$bin" "${sweep[@]}" --out sweep-local >/dev/null 2>sweep-local.err ||
  fail "local sweep: $(tail -3 sweep-local.err)"
"${plain_mpi[@]}" -n 2 "$bin" "${sweep[@]}" --launcher mpi --out sweep-ranks >/dev/null \
  2>sweep-ranks.err || fail "mpi sweep: $(tail -5 sweep-ranks.err)"
python3 - <<'PY' || fail "the MPI sweep ranks its points differently"
import json
a, b = (json.load(open(f"{d}/sweep.json")) for d in ("sweep-local", "sweep-ranks"))
assert a["ranking"] == b["ranking"] and a["points"] == b["points"], "sweep.json differs"
PY

# 5. Options where they do not apply.
expect_error "local under mpirun" "each of which would run the whole experiment" \
  "${plain_mpi[@]}" -n 2 "$bin" "${run[@]}" --launcher local --out n1
expect_error "--jobs with mpi" "--threads-per-rank trainings on every rank" \
  "$bin" "${run[@]}" --launcher mpi --jobs 2 --out n2
expect_error "--threads-per-rank locally" "only with the MPI launcher" \
  "$bin" "${run[@]}" --threads-per-rank 2 --out n3
expect_error "--rank-timeout locally" "only with the MPI launcher" \
  "$bin" "${run[@]}" --rank-timeout 5 --out n4
expect_error "bad launcher" "--launcher" "$bin" "${run[@]}" --launcher slurm --out n5
expect_error "bad timeout" "--rank-timeout" "$bin" "${run[@]}" --launcher mpi --rank-timeout 0 \
  --out n6

finish "MPI launcher CLI"
