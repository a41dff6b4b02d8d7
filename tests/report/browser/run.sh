#!/usr/bin/env bash
# The report.html of a tiny suite in a real browser: Debian's headless chromium, driven by
# playwright-core (report-assets/package-lock.json, installed into the build by CMake; it
# downloads no browser). Usage: run.sh AUVTRACK NPM_DIR ARTIFACT_DIR. Exits 77 (skipped) with the
# reason where chromium, node or playwright-core is absent.
set -uo pipefail
bin="$1"
npm_dir="$2"
artifacts="$3"
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/../../cli/common.sh"

chromium_bin="${AUVTRACK_CHROMIUM:-$(command -v chromium || true)}"
if [ -z "$chromium_bin" ]; then
  echo "SKIP: chromium is absent (scripts/install-deps.sh installs Debian's chromium)"
  exit 77
fi
if ! command -v node >/dev/null || [ ! -d "$npm_dir/node_modules/playwright-core" ]; then
  echo "SKIP: node or playwright-core is absent (CMake installs it with npm ci into $npm_dir)"
  exit 77
fi
mkdir -p "$artifacts"

# A tiny suite: two short tasks (a uniform current; drifting vortices and an obstacle), a
# learner with a tiny budget where this auvtrack has LibTorch, and the guidance law.
printf 'name = "calm"\n[time]\nmax_decisions = 80\n[auv]\nstarts_m = [[4.0, 4.0], [4.0, 3.0]]\n[current]\nbackground_mps = [0.02, 0.0]\n' >"$dir/calm.toml"
printf 'name = "vortex"\n[time]\nmax_decisions = 80\n[auv]\nstarts_m = [[4.0, 4.0], [4.0, 3.0]]\n[[current.vortex]]\ncentre_m = [2.0, 2.0]\ncore_radius_m = 2.0\nstrength_m2ps = 0.5\ndrift_mps = [-0.02, 0.0]\n[[obstacle]]\ncentre_m = [-3.0, 1.0]\nradius_m = 0.8\n' >"$dir/vortex.toml"
args=(--tasks "$dir/calm.toml,$dir/vortex.toml" --eval-episodes 4 --plain-progress)
if have_torch "$bin"; then
  write_tiny_train_config "$dir/train.toml"
  printf 'rollout_steps = 40\nminibatches = 2\nppo_epochs = 2\n' >>"$dir/train.toml"
  args+=(--algos mappo,lgvf --seeds 2 --config "$dir/train.toml" --total-steps 160)
else
  args+=(--algos lgvf,lgvf-current --seeds 1)
fi
command -v gnuplot >/dev/null || args+=(--no-figures)
if ! "$bin" suite "${args[@]}" --out "$dir/s" >"$dir/s.out" 2>"$dir/s.err"; then
  echo "FAIL: the suite: $(tail -5 "$dir/s.err")"
  exit 1
fi
[ -s "$dir/s/report.html" ] || { echo "FAIL: the suite wrote no report.html"; exit 1; }

# The same folder without figures and trajectories: the page says what is missing.
cp -r "$dir/s" "$dir/bare"
find "$dir/bare" \( -name replays -o -name figures \) -type d -prune -exec rm -rf {} +
find "$dir/bare" -name trajectory.csv -delete
"$bin" report --html "$dir/bare" >/dev/null || { echo "FAIL: report --html of the bare folder"; exit 1; }

NODE_PATH="$npm_dir/node_modules" AUVTRACK_CHROMIUM="$chromium_bin" \
  node "$here/browser_test.js" "$dir/s" "$dir/bare" "$artifacts"
