#!/usr/bin/env bash
# The main job: installs the packages, builds, trains MASAC on the embedded `paper` scenario,
# evaluates it over 100 episodes next to the classical LGVF controller, and writes the
# evaluation JSON and a trajectory to out/. Budget: MAIN_STEPS env decisions (default 300000,
# about 15 minutes on a 2-core machine). Re-running resumes an interrupted training run.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
steps="${MAIN_STEPS:-300000}"
run=out/masac-paper-seed1
mkdir -p out
if [ -f "$run/config.toml" ]; then
  ./build/auvtrack train --resume "$run" --total-steps "$steps"
else
  ./build/auvtrack train --algo masac --scenario paper --seed 1 --out "$run" --total-steps "$steps"
fi
./build/auvtrack eval --run "$run" --episodes 100 --seed 1000 --trajectory out/masac-trajectory.csv \
  | tee out/masac-eval.json
./build/auvtrack eval --policy lgvf --scenario paper --episodes 100 --seed 1000 \
  --trajectory out/lgvf-trajectory.csv | tee out/lgvf-eval.json
echo "evaluations in out/masac-eval.json and out/lgvf-eval.json" >&2
