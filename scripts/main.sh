#!/usr/bin/env bash
# The main job: installs the packages, builds, and runs the whole experiment on the embedded
# `paper` scenario with `auvtrack reproduce`: MASAC, MADDPG and MAPPO trained with MAIN_SEEDS
# (default 3) seeds each, every policy and the classical LGVF controller evaluated on the same
# 100 episodes, and out/reproduce/report.md, report.json and the figures (Fig. 2-5) written.
# Budget: MAIN_BUDGET (quick, the default: about 30 minutes on 2 cores after the build; or
# paper, the 500-episode protocol, hours). MAIN_STEPS=N trains every run for N env decisions
# instead; MAIN_OUT names the output folder. Re-running resumes (docs/reproduce.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
args=(--budget "${MAIN_BUDGET:-quick}" --seeds "${MAIN_SEEDS:-3}" --out "${MAIN_OUT:-out/reproduce}")
if [ -n "${MAIN_STEPS:-}" ]; then args+=(--total-steps "$MAIN_STEPS"); fi
./build/auvtrack reproduce "${args[@]}"
